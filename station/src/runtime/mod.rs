//! Live sessions: the link, the gamepad and the terminal around the pure core.
//!
//! The terminal UI runs on the main thread and only renders snapshots; the control loop runs on its own
//! thread at the LoLA cycle and publishes them. Without `--robot`, the simulator and the robot core run in
//! this process, driven by the same session driver as a real robot's link.

pub mod connect;
pub mod drive;
pub mod headless;
pub mod live;
pub mod live_pad;
pub mod record;
pub mod review;
pub mod signals;
pub mod snapshot_update;

use std::process::ExitCode;

use control::station::{Station, StationConfig};

use crate::cli::Cli;
use crate::commands::CommandResult;
use crate::setup::{WalkChoice, station_config_at};
use crate::ui::{SharedSnapshot, UiSnapshot};

/// Open the operator UI for a live (or loopback) session, or review mode with `--replay`.
pub fn operator_session(cli: &Cli) -> CommandResult {
    // Before anything is opened or recorded: without a terminal there is no UI, and a session nobody can
    // see or stop must not start (nor leave an empty log behind).
    if !has_terminal() {
        return Err(NO_TERMINAL.into());
    }
    if let Some(path) = &cli.replay {
        return review::review_session(path);
    }
    recover_earlier_logs();
    let disturbances = cli.disturbances.config()?;
    // A broken calibration file stops the session before it connects, with the file named.
    let robot_imu = match &cli.robot {
        Some(_) => crate::setup::load_imu_calibration(cli.imu_calibration.as_deref())?,
        None => None,
    };
    let connection = match &cli.robot {
        Some(robot) => connect::connect_robot(robot)?,
        None => connect::loopback(sim::SimConfig {
            course: sim::Course::parse(&cli.terrain)?,
            seed: cli.seed,
            disturbances,
            // The operator watches this robot in real time: its arms move (fall protection's poses).
            arms: sim::ArmModel::Actuated,
            ..sim::SimConfig::default()
        })?,
    };
    let config = station_config_at(&WalkChoice::Gait, cli.timing)?;
    // The loopback robot is calibrated on a level floor first, as a real one is in the lab; a real
    // robot's calibration is its file (`--imu-calibration`, or the user's `imu_calibration.json`).
    let config = match &cli.robot {
        Some(_) => StationConfig {
            imu_calibration: robot_imu,
            ..config
        },
        None => session::lockstep::imu::calibrated_for_simulator(config, cli.seed)?,
    };
    let mut initial = UiSnapshot::default();
    initial.robot.kind = connection.kind;
    initial.terrain.imu_calibrated = Some(config.imu_calibration.is_some());
    let snapshot = SharedSnapshot::new(initial);
    let station = Station::new(config);
    // Recordings are named after the robot: its address, or the loopback simulator.
    let session = match &cli.robot {
        Some(robot) => record::live_session(robot, None),
        None => record::live_session("loopback-sim", Some((cli.seed, &disturbances))),
    };
    let (recorder, recorder_failure) =
        match record::LiveRecorder::start_with(cli.record.as_deref(), session.clone(), station.config()) {
            Ok(recorder) => (Some(recorder), None),
            Err(error) => (None, Some(format!("recording could not start: {error}"))),
        };
    signals::finish_on_signal(recorder.as_ref().map(record::LiveRecorder::finish_handle))?;
    let running = live::LiveLoop::spawn(
        connection.robot,
        station,
        snapshot.clone(),
        recorder,
        session,
        recorder_failure,
    )?;
    let bindings = crate::ui::load_bindings_or_default(crate::ui::default_config_path().as_deref());
    let ui_result = crate::ui::run(snapshot, running.actions.clone(), bindings);
    let loop_result = running.stop();
    drop(connection.link);
    ui_result?;
    let report = loop_result?;
    // The operator saw the alarm; the exit status tells scripts and the shell that the log is incomplete.
    if let Some(failure) = report.recorder_failure {
        return Err(format!("the session ended, but its recording failed: {failure}").into());
    }
    Ok(ExitCode::SUCCESS)
}

/// Why the operator UI did not start without a terminal, in one line.
pub const NO_TERMINAL: &str = "the operator UI needs a terminal, and stdin or stdout is not one; \
     run it in a terminal, or use `station run` for a headless session (nothing was recorded)";

/// Whether stdin and stdout are both a terminal, as the UI's raw mode and alternate screen need.
pub fn has_terminal() -> bool {
    use std::io::IsTerminal;
    std::io::stdin().is_terminal() && std::io::stdout().is_terminal()
}

/// Unfinished logs of earlier sessions (a crash, a kill) are recovered before a new session starts.
fn recover_earlier_logs() {
    let Ok(directory) = logs::default_log_dir() else {
        return;
    };
    match logs::reader::recover_unfinished_in(&directory) {
        Ok(report) => {
            for recovered in &report.recovered {
                eprintln!("station: an unfinished log of an earlier session: {recovered}");
            }
            for (path, reason) in &report.failed {
                eprintln!(
                    "station: an unfinished log could not be recovered: {}: {reason}",
                    path.display()
                );
            }
        }
        Err(error) => eprintln!(
            "station: could not check {} for unfinished logs: {error}",
            directory.display()
        ),
    }
}
