//! `station run --realtime`: the live path without a terminal. The loopback simulator (the simulator and
//! the robot core in this process), the same control loop as the operator UI ([`super::live::LiveLoop`]),
//! and a scripted operator who arms and walks at the start and disarms at the end. It runs on the wall
//! clock, so it measures what lockstep cannot: the threads, the pad path and the recorder under real
//! timing.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use control::station::Station;
use serde::Serialize;

use super::connect::{ConnectError, loopback};
use super::live::LiveLoop;
use super::record::LiveRecorder;
use crate::setup::{WalkChoice, station_config_at};
use crate::ui::snapshot::RobotKind;
use crate::ui::{OperatorAction, SharedSnapshot, SnapshotSource, UiSnapshot};

/// How long the link may take to come up before the run gives up.
const LINK_TIMEOUT: Duration = Duration::from_secs(10);

/// What to run.
#[derive(Debug, Clone)]
pub struct RealtimeRun {
    /// The course under the simulated robot.
    pub course: sim::Course,
    /// Seed of the simulator's noise and disturbances.
    pub seed: u64,
    /// Wall-clock time to walk.
    pub duration: Duration,
    /// Where to record: a file, the default log directory (`None`), or nothing (`record: false`).
    pub record_path: Option<PathBuf>,
    /// Whether to record at all.
    pub record: bool,
    /// Which gaits to walk: at `Paper` timing the shipped terrain model classifies and switches gaits.
    pub timing: crate::setup::GaitTiming,
    /// The simulator's pushes and actuation errors.
    pub disturbances: sim::DisturbanceConfig,
}

/// What the run measured; the field names match `station run --json` in lockstep where they overlap.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RealtimeReport {
    /// Wall-clock seconds walked.
    pub duration_s: f64,
    /// Distance along the course at the end, m (simulator ground truth).
    pub distance_m: f64,
    /// Whether the robot fell.
    pub fell: bool,
    /// Gait switches the station made.
    pub gait_switches: usize,
    /// The terrain decision at the end (after the first classified phase), e.g. `uphill`.
    pub terrain_estimate: Option<String>,
    /// The recording, if any.
    pub log: Option<PathBuf>,
    /// Body cycles the robot core ran.
    pub agent_cycles: u64,
    /// Cycles that started more than a cycle late (the control loop, and with it the simulated body,
    /// fell behind the wall clock).
    pub missed_cycles: u64,
    /// Heartbeat round trip p99, ms, at the end: `None` on the loopback simulator, which has no link.
    pub round_trip_p99_ms: Option<f64>,
    /// Always `true`: this run was paced by the wall clock, not lockstep.
    pub realtime: bool,
}

/// Run the live loop headless for `run.duration` and report.
pub fn run_realtime(run: &RealtimeRun) -> Result<RealtimeReport, ConnectError> {
    let connection = loopback(sim::SimConfig {
        course: run.course.clone(),
        seed: run.seed,
        disturbances: run.disturbances,
        ..sim::SimConfig::default()
    })?;
    let mut initial = UiSnapshot::default();
    initial.robot.kind = RobotKind::Simulator;
    let snapshot = SharedSnapshot::new(initial);
    // The loopback robot is calibrated on a level floor first, as `station run` does in lockstep.
    let config = station_config_at(&WalkChoice::Gait, run.timing)?;
    let station = Station::new(session::lockstep::imu::calibrated_for_simulator(
        config, run.seed,
    )?);
    let session = super::record::live_session("loopback-sim", Some((run.seed, &run.disturbances)));
    let recorder = if run.record {
        Some(LiveRecorder::start_with(
            run.record_path.as_deref(),
            session.clone(),
            station.config(),
        )?)
    } else {
        None
    };
    let log = recorder.as_ref().map(|recorder| recorder.path().to_owned());
    let running = LiveLoop::spawn(
        connection.robot,
        station,
        snapshot.clone(),
        recorder,
        session,
        None,
    )?;
    let outcome = operate(connection.link.as_deref(), &running.actions, run.duration);
    let report = running.stop()?;
    let walked = outcome?;
    // A run whose recording failed did not do what it was asked: say why and exit non-zero.
    if let Some(failure) = report.recorder_failure {
        return Err(format!("the run finished but its recording failed: {failure}").into());
    }
    let loop_outcome = report.outcome;

    let mut last = UiSnapshot::default();
    snapshot.copy_latest(&mut last);
    let truth = loop_outcome.truth;
    Ok(RealtimeReport {
        duration_s: walked.as_secs_f64(),
        distance_m: truth.map_or(0.0, |truth| truth.distance),
        fell: truth.is_some_and(|truth| truth.fallen),
        gait_switches: last.gait.switches.len(),
        terrain_estimate: last
            .terrain
            .estimate
            .map(|estimate| estimate.class.label().to_owned()),
        log: log.filter(|path| Path::new(path).exists()),
        agent_cycles: loop_outcome.body_cycles.map_or(0, |cycles| cycles.completed),
        missed_cycles: loop_outcome.late_cycles + loop_outcome.body_cycles.map_or(0, |cycles| cycles.missed),
        round_trip_p99_ms: loop_outcome.round_trip_p99.map(|p99| p99.as_secs_f64() * 1e3),
        realtime: true,
    })
}

/// The scripted operator: wait for the link (if there is one), arm, walk for `duration`, stand and disarm. Returns how long
/// the walk lasted.
fn operate(
    link: Option<&link::BlockingStationLink>,
    actions: &std::sync::mpsc::Sender<OperatorAction>,
    duration: Duration,
) -> Result<Duration, ConnectError> {
    let waiting = Instant::now();
    while link.is_some_and(|link| link.control() != link::ControlState::Allowed) {
        if waiting.elapsed() > LINK_TIMEOUT {
            return Err(format!(
                "the loopback link did not come up within {} s",
                LINK_TIMEOUT.as_secs_f64()
            )
            .into());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let send = |action| {
        actions
            .send(action)
            .map_err(|_| "the control loop stopped early".to_owned())
    };
    send(OperatorAction::Arm)?;
    std::thread::sleep(Duration::from_millis(300));
    send(OperatorAction::Walk)?;
    let walking = Instant::now();
    std::thread::sleep(duration);
    let walked = walking.elapsed();
    send(OperatorAction::Stand)?;
    std::thread::sleep(Duration::from_millis(300));
    send(OperatorAction::Disarm)?;
    std::thread::sleep(Duration::from_millis(100));
    Ok(walked)
}
