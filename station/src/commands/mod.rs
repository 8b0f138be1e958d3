//! The station's own subcommands, one file each (the lab's tools are in the `lab` crate). Every handler returns an exit code or an error
//! whose message names the file, field or value involved; `main` prints it on one line.

pub mod calibrate_imu;
pub mod deploy;
pub mod discover;
pub mod fleet;
pub mod logs;
pub mod logs_fetch;
pub mod pad;
pub mod pair;
pub mod run;

pub use session::disturbances;

use std::process::ExitCode;

/// What a subcommand returns: an exit code, or an error for `main` to print.
pub type CommandResult = Result<ExitCode, Box<dyn std::error::Error + Send + Sync>>;

/// The robots a fleet command (`deploy`, `fleet`, `logs fetch`) works on: the station's configuration
/// directory (`--config-dir`, or the user's), the inventory's path (`--inventory`, or `robots.toml` in that
/// directory) and the entries named (every robot when none is named).
pub struct FleetSelection {
    /// The station's configuration directory (its key and pinned agents).
    pub config_dir: std::path::PathBuf,
    /// The inventory file read.
    pub inventory_path: std::path::PathBuf,
    /// The robots selected, in inventory order.
    pub robots: Vec<crate::fleet::RobotEntry>,
}

impl FleetSelection {
    /// Resolve the directory and inventory and select `names` from it; errors name the file.
    pub fn resolve(
        config_dir: Option<&std::path::Path>,
        inventory: Option<&std::path::Path>,
        names: &[String],
    ) -> Result<Self, Box<dyn std::error::Error + Send + Sync>> {
        let config_dir = match config_dir {
            Some(directory) => directory.to_owned(),
            None => crate::link_client::default_config_dir()?,
        };
        let inventory_path = inventory
            .map(std::path::Path::to_owned)
            .unwrap_or_else(|| crate::fleet::Inventory::default_path(&config_dir));
        let robots = crate::fleet::Inventory::load(&inventory_path)?.select(names)?;
        Ok(FleetSelection {
            config_dir,
            inventory_path,
            robots,
        })
    }
}

/// A refused argument found after parsing (an option that does nothing in the chosen mode, a value only
/// the run can check): `main` prints it on one line and exits with status 2, as clap's own refusals do.
/// Runtime failures stay ordinary errors and exit with status 1.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

impl UsageError {
    /// A refusal with this message (it names the flag and the accepted form).
    pub fn boxed(message: impl Into<String>) -> Box<dyn std::error::Error + Send + Sync> {
        Box::new(UsageError(message.into()))
    }
}

/// The exit status of a failed command: 2 for a refused argument, 1 for anything else.
pub fn failure_code(error: &(dyn std::error::Error + Send + Sync + 'static)) -> ExitCode {
    if error.downcast_ref::<UsageError>().is_some()
        || error
            .downcast_ref::<session::disturbances::DisturbanceError>()
            .is_some()
        || error.downcast_ref::<session::output::OutputExists>().is_some()
    {
        ExitCode::from(2)
    } else {
        ExitCode::FAILURE
    }
}

/// A clap value parser for seconds: a positive, finite number (`--duration 30`, `--duration 0.5`).
pub fn positive_seconds(text: &str) -> Result<f64, String> {
    match text.trim().parse::<f64>() {
        Ok(value) if value.is_finite() && value > 0.0 => Ok(value),
        _ => Err("expected a positive number of seconds, e.g. 60 or 0.5".to_owned()),
    }
}

/// A clap value parser for a simulator course, checked when the command line is read so a bad segment
/// is refused with the flag named (`--terrain uphill:abc`).
pub fn course(text: &str) -> Result<String, String> {
    sim::Course::parse(text)
        .map(|_| text.to_owned())
        .map_err(|error| format!("{error}; expected e.g. flat, uphill:4 or flat:1.0,uphill:4:1.5"))
}
