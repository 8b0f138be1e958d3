//! The command-line surface of the `station` binary.
//!
//! The shape is fixed here so that docs, tests and scripts can rely on it; each subcommand's arguments and
//! behaviour live in its own file under `commands/`.

use std::path::PathBuf;

use clap::parser::ValueSource;
use clap::{ArgMatches, CommandFactory, FromArgMatches, Parser, Subcommand};

use crate::commands;

/// Operator station for the NAO humanoid robot.
///
/// With no subcommand, opens the terminal UI: against the agent at `--robot`, or against the built-in
/// loopback simulator when no robot is given.
#[derive(Debug, Parser)]
#[command(name = "station", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    /// Connect to a real agent at `HOST[:PORT]` instead of the loopback simulator.
    #[arg(long, value_name = "HOST[:PORT]", global = false)]
    pub robot: Option<String>,
    /// The robot's IMU calibration (`station calibrate-imu`), instead of `imu_calibration.json` in the
    /// user's calibration directory; without either, terrain recognition reads the raw IMU (`--robot`
    /// only: the loopback simulator measures its own robot).
    #[arg(long, value_name = "FILE")]
    pub imu_calibration: Option<PathBuf>,
    /// Open a recorded log in review mode instead of a live session.
    #[arg(long, value_name = "FILE", conflicts_with = "robot")]
    pub replay: Option<PathBuf>,
    /// Record the session to this MCAP file instead of the default log directory.
    #[arg(long, value_name = "PATH")]
    pub record: Option<PathBuf>,
    /// Terrain course for the loopback simulator, e.g. `flat`, `uphill:4` or `flat:1.0,uphill:4:1.5`.
    #[arg(long, value_name = "COURSE", default_value = "flat", value_parser = commands::course)]
    pub terrain: String,
    /// Seed of the loopback simulator's noise and disturbances.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Gait timing of the operator session: `ordinary` (the 0.8 s walk) or `paper` (the TDSM paper's
    /// 12.8 s period in 32 phases of 0.4 s, the timing the shipped terrain model classifies, so terrain
    /// recognition switches gaits live).
    #[arg(long, value_enum, default_value_t = crate::setup::GaitTiming::Ordinary)]
    pub timing: crate::setup::GaitTiming,
    /// The loopback simulator's pushes and actuation errors (defaults: the frozen benchmark's profile);
    /// `--push-rate 0` gives a calm walk to practise demonstrating on.
    #[command(flatten)]
    pub disturbances: commands::disturbances::DisturbanceArgs,
    /// The operator session's gait database and terrain model, when not the user's or the embedded ones.
    #[command(flatten)]
    pub calibration: crate::setup::CalibrationArgs,
    /// How recordings split into parts and how many parts they keep (docs/logs.md).
    #[command(flatten)]
    pub recording: commands::logs::RecordingArgs,
    /// What to do; omit for the operator UI.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The station's subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Headless session: lockstep by default, `--realtime` for the live loopback path.
    Run(commands::run::RunArgs),
    /// The lab's research tools (also the `lab` binary).
    #[command(flatten)]
    Lab(lab::LabCommand),
    /// Log review: info, check, recover, export, cut and replay.
    Logs(commands::logs::LogsArgs),
    /// Pairing keys between this station and an agent.
    Pair(commands::pair::PairArgs),
    /// Gamepad tools.
    Pad(commands::pad::PadArgs),
    /// A robot's IMU offsets from a log of it standing still on a level floor.
    CalibrateImu(commands::calibrate_imu::CalibrateImuArgs),
    /// Build the NAO agent and install it on robots of the inventory (docs/fleet.md).
    Deploy(commands::deploy::DeployArgs),
    /// List the robots whose agents announce themselves on the network, paired or not.
    Discover(commands::discover::DiscoverArgs),
    /// The fleet board: every robot of the inventory in one table, and one key that stops them all.
    Fleet(commands::fleet::FleetArgs),
}

/// The operator UI's options that only the loopback simulator uses (`--robot` and `--replay` refuse them).
const SIMULATOR_OPTIONS: [(&str, &str); 7] = [
    ("terrain", "--terrain"),
    ("seed", "--seed"),
    ("push_rate", "--push-rate"),
    ("push_impulse", "--push-impulse"),
    ("push_ms", "--push-ms"),
    ("actuation_noise", "--actuation-noise"),
    ("backlash_deg", "--backlash-deg"),
];

/// The operator UI's options that only a real robot's session uses (the loopback simulator and
/// `--replay` refuse them).
const ROBOT_OPTIONS: [(&str, &str); 1] = [("imu_calibration", "--imu-calibration")];

/// The operator UI's options that only a live session uses (`--replay` refuses them).
const LIVE_OPTIONS: [(&str, &str); 4] = [
    ("record", "--record"),
    ("timing", "--timing"),
    ("gait_database", "--gait-database"),
    ("tdsm_model", "--tdsm-model"),
];

/// How recordings split and what they keep (`commands::logs::RecordingArgs`, global flags): they act only
/// where something is recorded.
const RECORDING_OPTIONS: [(&str, &str); 4] = [
    ("split_size", "--split-size"),
    ("split_minutes", "--split-minutes"),
    ("keep_parts", "--keep-parts"),
    ("keep_size", "--keep-size"),
];

/// The commands whose `--force` only lets one output file be overwritten, with that file's option: without
/// it, `--force` has nothing to overwrite.
const FORCE_NEEDS: [(&[&str], &str, &str); 5] = [
    (&["run"], "plot", "--plot"),
    (&["trial"], "plot", "--plot"),
    (&["merge"], "plot", "--plot"),
    (&["tdsm", "eval"], "png", "--png"),
    (&["policy", "show"], "plot", "--plot"),
];

/// The calibration files every session command reads, whether given before or after its name.
const CALIBRATION_OPTIONS: [&str; 2] = ["gait_database", "tdsm_model"];

fn given(matches: &ArgMatches, id: &str) -> bool {
    matches!(
        matches.value_source(id),
        Some(ValueSource::CommandLine | ValueSource::EnvVariable)
    )
}

/// Refuse an option that does nothing in the mode the rest of the command line chose, naming the mode:
/// the operator UI's options before a subcommand, simulator options with `--robot`, live options with
/// `--replay`. `None` when every option given takes effect.
pub fn option_without_effect(matches: &ArgMatches) -> Option<String> {
    ui_option_without_effect(matches)
        .or_else(|| recording_option_without_effect(matches))
        .or_else(|| force_without_effect(matches))
}

/// The operator UI's own options, refused before a subcommand and in the UI modes they do not act in.
fn ui_option_without_effect(matches: &ArgMatches) -> Option<String> {
    let mut every = SIMULATOR_OPTIONS
        .iter()
        .chain(LIVE_OPTIONS.iter())
        .chain(ROBOT_OPTIONS.iter());
    if let Some((name, _)) = matches.subcommand() {
        // The calibration files given before a subcommand do reach it (`station --gait-database F run`,
        // `session::setup::resolve_gait_database`), so only the other UI options are refused.
        return every
            .chain([("robot", "--robot"), ("replay", "--replay")].iter())
            .filter(|(id, _)| !CALIBRATION_OPTIONS.contains(id))
            .find(|(id, _)| given(matches, id))
            .map(|(_, flag)| {
                format!(
                    "{flag} is an option of the operator UI and does nothing for `station {name}`; \
                     give the subcommand's own options after its name (see station {name} --help)"
                )
            });
    }
    if given(matches, "replay") {
        return every.find(|(id, _)| given(matches, id)).map(|(_, flag)| {
            format!(
                "{flag} does nothing in review mode (--replay): the log already holds the robot, the \
                 terrain and the gaits it recorded"
            )
        });
    }
    if !given(matches, "robot")
        && let Some((_, flag)) = ROBOT_OPTIONS.iter().find(|(id, _)| given(matches, id))
    {
        return Some(format!(
            "{flag} does nothing without --robot: the loopback simulator calibrates its own robot on a \
             level floor before the session"
        ));
    }
    if given(matches, "robot") {
        return SIMULATOR_OPTIONS
            .iter()
            .find(|(id, _)| given(matches, id))
            .map(|(_, flag)| {
                format!(
                    "{flag} does nothing with --robot: it sets up the loopback simulator, which a session \
                     with a real robot does not run"
                )
            });
    }
    None
}

/// The mode of the command line in which nothing is recorded, named for a person; `None` when something is.
fn mode_without_recording(matches: &ArgMatches) -> Option<String> {
    let Some((name, command)) = matches.subcommand() else {
        return given(matches, "replay").then(|| "review mode (--replay)".to_owned());
    };
    match name {
        // The fleet board records every robot it watches (to --record-dir or the log directory).
        "collect" | "demonstrate" | "fleet" => None,
        "run" => given(command, "no_record").then(|| "`station run --no-record`".to_owned()),
        "trial" => (!given(command, "record_dir")).then(|| "`station trial` without --record-dir".to_owned()),
        _ => Some(format!("`station {name}`, which records nothing")),
    }
}

/// A recording's split and keep options where nothing is recorded.
fn recording_option_without_effect(matches: &ArgMatches) -> Option<String> {
    let (_, flag) = RECORDING_OPTIONS.iter().find(|(id, _)| given(matches, id))?;
    let mode = mode_without_recording(matches)?;
    Some(format!(
        "{flag} does nothing in {mode}: it only shapes recordings"
    ))
}

/// `--force` on a command whose only file to overwrite is an optional plot that was not asked for.
fn force_without_effect(matches: &ArgMatches) -> Option<String> {
    let mut path = Vec::new();
    let mut deepest = matches;
    while let Some((name, command)) = deepest.subcommand() {
        path.push(name);
        deepest = command;
    }
    let (_, output, flag) = FORCE_NEEDS
        .iter()
        .find(|(command, _, _)| *command == path.as_slice())?;
    (given(deepest, "force") && !given(deepest, output)).then(|| {
        format!(
            "--force does nothing in `station {}` without {flag}: there is no file to overwrite",
            path.join(" ")
        )
    })
}

/// Parse the command line. Bad arguments print one line naming the problem and exit with status 2,
/// as do options that do nothing in the mode chosen ([`option_without_effect`]); `--help` and
/// `--version` print as usual and exit 0. The top-level calibration flags are recorded for the sessions
/// `runtime` builds (`setup::use_for_process`); nothing is read until a session starts.
pub fn parse() -> Cli {
    let parsed = Cli::command()
        .try_get_matches()
        .and_then(|matches| Cli::from_arg_matches(&matches).map(|cli| (cli, matches)));
    match parsed {
        Ok((cli, matches)) => {
            if let Some(message) = option_without_effect(&matches) {
                refuse(&message);
            }
            crate::setup::use_for_process(cli.calibration.clone());
            cli
        }
        Err(error) => match error.kind() {
            clap::error::ErrorKind::DisplayHelp
            | clap::error::ErrorKind::DisplayVersion
            | clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => error.exit(),
            _ => refuse(&one_line(&error)),
        },
    }
}

/// clap's message spans several lines (reason, indented details, usage); keep the reason and its details
/// on one line so scripts and operators see the whole cause at once.
pub fn one_line(error: &clap::Error) -> String {
    let rendered = error.render().to_string();
    let reason: Vec<&str> = rendered
        .lines()
        .take_while(|line| !line.trim().is_empty())
        .map(str::trim)
        .collect();
    reason.join(" ").trim_start_matches("error: ").to_owned()
}

fn refuse(message: &str) -> ! {
    eprintln!("station: {message} (see --help)");
    std::process::exit(2);
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn command_line_is_consistent() {
        Cli::command().debug_assert();
    }

    fn refusal(arguments: &[&str]) -> Option<String> {
        let matches = Cli::command()
            .try_get_matches_from(std::iter::once("station").chain(arguments.iter().copied()))
            .expect("parses");
        option_without_effect(&matches)
    }

    #[test]
    fn options_without_effect_in_the_mode_are_refused_by_name() {
        assert_eq!(refusal(&[]), None);
        assert_eq!(refusal(&["--terrain", "uphill:4", "--seed", "3"]), None);
        assert_eq!(refusal(&["--robot", "nao.local", "--timing", "paper"]), None);
        let robot = refusal(&["--robot", "nao.local", "--terrain", "uphill:4"]).unwrap_or_default();
        assert!(
            robot.starts_with("--terrain does nothing with --robot"),
            "{robot}"
        );
        let review = refusal(&["--replay", "a.mcap", "--push-rate", "0"]).unwrap_or_default();
        assert!(
            review.starts_with("--push-rate does nothing in review mode"),
            "{review}"
        );
        let before = refusal(&["--seed", "2", "run"]).unwrap_or_default();
        assert!(before.contains("`station run`"), "{before}");
    }

    #[test]
    fn recording_options_are_refused_where_nothing_records() {
        assert_eq!(refusal(&["--split-size", "64"]), None);
        assert_eq!(refusal(&["run", "--keep-parts", "3"]), None);
        assert_eq!(refusal(&["collect", "--out", "d", "--split-minutes", "5"]), None);
        assert_eq!(
            refusal(&[
                "trial",
                "--method",
                "open-loop",
                "--record-dir",
                "d",
                "--keep-size",
                "9"
            ]),
            None
        );
        let pair = refusal(&["pair", "--split-size", "64"]).unwrap_or_default();
        assert!(
            pair.starts_with("--split-size does nothing in `station pair`, which records nothing"),
            "{pair}"
        );
        let before = refusal(&["--keep-parts", "2", "discover"]).unwrap_or_default();
        assert!(
            before.starts_with("--keep-parts does nothing in `station discover`"),
            "{before}"
        );
        let unrecorded = refusal(&["run", "--no-record", "--split-minutes", "1"]).unwrap_or_default();
        assert!(unrecorded.contains("`station run --no-record`"), "{unrecorded}");
        let trial = refusal(&["trial", "--method", "open-loop", "--keep-size", "9"]).unwrap_or_default();
        assert!(trial.contains("`station trial` without --record-dir"), "{trial}");
        let review = refusal(&["--replay", "a.mcap", "--split-size", "1"]).unwrap_or_default();
        assert!(review.contains("review mode (--replay)"), "{review}");
    }

    #[test]
    fn force_without_the_file_it_overwrites_is_refused() {
        assert_eq!(refusal(&["run", "--plot", "p.png", "--force"]), None);
        assert_eq!(refusal(&["collect", "--out", "d", "--force"]), None);
        assert_eq!(refusal(&["fleet", "--split-minutes", "5"]), None);
        let run = refusal(&["run", "--force"]).unwrap_or_default();
        assert_eq!(
            run,
            "--force does nothing in `station run` without --plot: there is no file to overwrite"
        );
        let eval = refusal(&["tdsm", "eval", "--logs", "d", "--force"]).unwrap_or_default();
        assert!(eval.contains("`station tdsm eval` without --png"), "{eval}");
        assert_eq!(
            refusal(&["tdsm", "eval", "--logs", "d", "--png", "f.png", "--force"]),
            None
        );
    }
}
