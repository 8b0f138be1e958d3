//! Live sessions: the link, the gamepad and the terminal around the pure core.
//!
//! The terminal UI runs on the main thread and only renders snapshots; the control loop runs on its own
//! thread at the LoLA cycle and publishes them. Without `--robot`, the simulator and the robot core run in
//! this process, driven by the same session driver as a real robot's link.

pub mod connect;
pub mod headless;
pub mod live;
pub mod live_pad;
pub mod record;
pub mod review;
pub mod signals;
pub mod snapshot_update;

use std::process::ExitCode;

use control::station::Station;

use crate::cli::Cli;
use crate::commands::CommandResult;
use crate::setup::{WalkChoice, station_config_at};
use crate::ui::{SharedSnapshot, UiSnapshot};

/// Open the operator UI for a live (or loopback) session, or review mode with `--replay`.
pub fn operator_session(cli: &Cli) -> CommandResult {
    if let Some(path) = &cli.replay {
        return review::review_session(path);
    }
    recover_earlier_logs();
    let disturbances = cli.disturbances.config()?;
    let connection = match &cli.robot {
        Some(robot) => connect::connect_robot(robot)?,
        None => connect::loopback(sim::SimConfig {
            course: sim::Course::parse(&cli.terrain)?,
            seed: cli.seed,
            disturbances,
            ..sim::SimConfig::default()
        })?,
    };
    let mut initial = UiSnapshot::default();
    initial.robot.kind = connection.kind;
    let snapshot = SharedSnapshot::new(initial);
    let station = Station::new(station_config_at(&WalkChoice::Gait, cli.timing)?);
    // Recordings are named after the robot: its address, or the loopback simulator.
    let session = match &cli.robot {
        Some(robot) => record::live_session(robot, None),
        None => record::live_session("loopback-sim", Some((cli.seed, &disturbances))),
    };
    let recorder =
        match record::LiveRecorder::start_with(cli.record.as_deref(), session.clone(), station.config()) {
            Ok(recorder) => Some(recorder),
            Err(error) => {
                snapshot.update(|s| s.recording.alert = Some(format!("recording could not start: {error}")));
                None
            }
        };
    signals::finish_on_signal(recorder.as_ref().map(record::LiveRecorder::finish_handle))?;
    let running = live::LiveLoop::spawn(connection.robot, station, snapshot.clone(), recorder, session)?;
    let bindings = crate::ui::load_bindings_or_default(crate::ui::default_config_path().as_deref());
    let ui_result = crate::ui::run(snapshot, running.actions.clone(), bindings);
    let loop_result = running.stop();
    drop(connection.link);
    ui_result?;
    loop_result?;
    Ok(ExitCode::SUCCESS)
}

/// Unfinished logs of earlier sessions (a crash, a kill) are recovered before a new session starts.
fn recover_earlier_logs() {
    let Ok(directory) = logs::default_log_dir() else {
        return;
    };
    match logs::reader::recover_unfinished_in(&directory) {
        Ok(report) => {
            for recovered in &report.recovered {
                eprintln!("station: recovered an unfinished log of an earlier session: {recovered:?}");
            }
            for failed in &report.failed {
                eprintln!("station: an unfinished log could not be recovered: {failed:?}");
            }
        }
        Err(error) => eprintln!(
            "station: could not check {} for unfinished logs: {error}",
            directory.display()
        ),
    }
}
