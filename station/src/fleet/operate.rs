//! Operating one robot of the fleet in the usual view, over the board's own link to it: the same control
//! loop, UI, keys and recording as `station --robot`, with the recording named after the robot's
//! inventory name. The board keeps monitoring the others meanwhile. The usual view's emergency-stop key
//! also triggers the fleet stop here (`on_emergency_stop`), so the one stop key stops every robot from
//! either screen.

use std::sync::Arc;
use std::sync::mpsc;

use control::station::Station;
use link::BlockingStationLink;
use session::RemoteRobot;

use crate::runtime::{live, record};
use crate::setup::{GaitTiming, WalkChoice, station_config_at};
use crate::ui::snapshot::RobotKind;
use crate::ui::{OperatorAction, SharedSnapshot, UiSnapshot};

/// Run the usual view on `link` until the operator quits it. `on_emergency_stop` runs (on a forwarding
/// thread) whenever the operator presses the emergency stop.
/// `imu_calibration` is the robot's calibration file (its inventory entry's); without one its raw IMU
/// is recognised.
pub fn operate(
    link: Arc<BlockingStationLink>,
    name: &str,
    imu_calibration: Option<&std::path::Path>,
    on_emergency_stop: impl Fn() + Send + 'static,
) -> Result<(), String> {
    // Only the entry's own file: the user's `imu_calibration.json` is one robot's, not every robot's.
    let imu = match imu_calibration {
        Some(path) => crate::setup::load_imu_calibration(Some(path))
            .map_err(|error| format!("robot {name}: {error}"))?,
        None => None,
    };
    let robot: live::LiveRobot =
        Box::new(RemoteRobot::new(Arc::clone(&link)).map_err(|error| format!("robot {name}: {error}"))?);
    let mut initial = UiSnapshot::default();
    initial.robot.kind = RobotKind::Real;
    initial.terrain.imu_calibrated = Some(imu.is_some());
    let snapshot = SharedSnapshot::new(initial);
    let mut config =
        station_config_at(&WalkChoice::Gait, GaitTiming::Ordinary).map_err(|error| error.to_string())?;
    config.imu_calibration = imu;
    let station = Station::new(config);
    // Named after the robot, so each robot of the team records to its own files.
    let session = record::live_session(name, None);
    let (recorder, recorder_failure) =
        match record::LiveRecorder::start_with(None, session.clone(), station.config()) {
            Ok(recorder) => (Some(recorder), None),
            Err(error) => (None, Some(format!("recording could not start: {error}"))),
        };
    let running = live::LiveLoop::spawn(
        robot,
        station,
        snapshot.clone(),
        recorder,
        session,
        recorder_failure,
    )
    .map_err(|error| format!("robot {name}: the control loop did not start: {error}"))?;
    let (actions, received) = mpsc::channel::<OperatorAction>();
    let forward_to = running.actions.clone();
    let forwarder = std::thread::Builder::new()
        .name("fleet-operate".into())
        .spawn(move || {
            for action in received {
                if matches!(action, OperatorAction::EmergencyStop) {
                    on_emergency_stop();
                }
                if forward_to.send(action).is_err() {
                    break;
                }
            }
        })
        .map_err(|error| format!("robot {name}: {error}"))?;
    let bindings = crate::ui::load_bindings_or_default(crate::ui::default_config_path().as_deref());
    let ui_result = crate::ui::run(snapshot, actions, bindings);
    let loop_result = running.stop();
    let _ = forwarder.join();
    ui_result.map_err(|error| format!("robot {name}: the terminal failed: {error}"))?;
    let report = loop_result?;
    match report.recorder_failure {
        Some(failure) => Err(format!(
            "robot {name}: the session ended, but its recording failed: {failure}"
        )),
        None => Ok(()),
    }
}
