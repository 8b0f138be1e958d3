//! The arguments and run of `station logs fetch ROBOT…` ([`crate::fleet::fetch`] does the copying).

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::CommandResult;
use crate::fleet::{SshOptions, fetch};

/// Arguments of `station logs fetch`.
#[derive(Debug, Args)]
pub struct FetchArgs {
    /// The robots, by inventory name; none: every robot.
    pub robots: Vec<String>,
    /// Where to put them: one directory per robot, `ROBOT-YYYYMMDD-HHMMSS` (default: `robot-logs`).
    #[arg(long, value_name = "DIR", default_value = "robot-logs")]
    pub into: PathBuf,
    /// The robot inventory (default: `robots.toml` in the config directory).
    #[arg(long, value_name = "FILE")]
    pub inventory: Option<PathBuf>,
    /// The station's configuration directory.
    #[arg(long, value_name = "DIR")]
    pub config_dir: Option<PathBuf>,
    /// An ssh configuration file (`ssh -F`) instead of `~/.ssh/config`.
    #[arg(long, value_name = "FILE")]
    pub ssh_config: Option<PathBuf>,
}

/// A UTC time stamp for directory names, from the system clock.
fn stamp() -> String {
    let seconds = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|time| time.as_secs())
        .unwrap_or(0);
    let days = seconds / 86_400;
    let (hour, minute, second) = (seconds / 3600 % 24, seconds / 60 % 60, seconds % 60);
    // Civil date from days since 1970 (Howard Hinnant's algorithm).
    let z = days as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}{month:02}{day:02}-{hour:02}{minute:02}{second:02}")
}

/// Run `station logs fetch`.
pub fn run(args: FetchArgs) -> CommandResult {
    let robots = super::FleetSelection::resolve(
        args.config_dir.as_deref(),
        args.inventory.as_deref(),
        &args.robots,
    )?
    .robots;
    let options = SshOptions {
        config: args.ssh_config.clone(),
        connect_timeout_s: 10,
        control_dir: None,
    };
    let stamp = stamp();
    let mut failed = 0;
    for robot in &robots {
        let directory = args.into.join(format!("{}-{stamp}", robot.name));
        match fetch::fetch(robot, &options, &directory) {
            Ok(fetched) => {
                let items: Vec<String> = fetched
                    .items
                    .iter()
                    .map(|(name, bytes)| format!("{name} ({bytes} bytes)"))
                    .collect();
                println!(
                    "{}: {} in {}",
                    robot.name,
                    items.join(", "),
                    fetched.directory.display()
                );
                for missing in &fetched.missing {
                    println!("{}: not fetched: {missing}", robot.name);
                }
            }
            Err(error) => {
                failed += 1;
                println!("{}: FAILED: {error}", robot.name);
            }
        }
    }
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_stamp_is_a_date_and_time() {
        let stamp = super::stamp();
        assert_eq!(stamp.len(), 15, "{stamp}");
        assert!(stamp.starts_with("20"), "{stamp}");
    }
}
