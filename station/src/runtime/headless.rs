//! `station run --realtime`: the live path without a terminal. An in-process agent on the simulator body,
//! reached over QUIC on 127.0.0.1, the same control loop as the operator UI ([`super::live::LiveLoop`]),
//! and a scripted operator who arms and walks at the start and disarms at the end. It runs on the wall
//! clock, so it measures what lockstep cannot: the link, the threads and the recorder under real timing.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use agent::body::sim::SimBody;
use control::station::Station;
use serde::Serialize;

use super::connect::{ConnectError, connect_loopback};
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
    /// Agent body cycles completed and missed.
    pub agent_cycles: u64,
    /// See `agent_cycles`.
    pub missed_cycles: u64,
    /// Heartbeat round trip p99, ms, at the end.
    pub round_trip_p99_ms: Option<f64>,
    /// Always `true`: this run used the real-time loopback link, not lockstep.
    pub realtime: bool,
}

/// Run the live loop headless for `run.duration` and report.
pub fn run_realtime(run: &RealtimeRun) -> Result<RealtimeReport, ConnectError> {
    let body = SimBody::new(sim::SimConfig {
        course: run.course.clone(),
        seed: run.seed,
        disturbances: run.disturbances,
        ..sim::SimConfig::default()
    })?;
    let simulator = body.handle();
    let connection = connect_loopback(Box::new(body))?;
    let link = Arc::new(connection.link);
    let mut initial = UiSnapshot::default();
    initial.robot.kind = RobotKind::Simulator;
    let snapshot = SharedSnapshot::new(initial);
    let station = Station::new(station_config_at(&WalkChoice::Gait, run.timing)?);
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
        Arc::clone(&link),
        station,
        snapshot.clone(),
        recorder,
        session,
        Some(simulator.clone()),
    )?;
    let outcome = operate(&link, &running.actions, run.duration);
    let loop_result = running.stop();
    let agent_statistics = connection
        .loopback_agent
        .as_ref()
        .map(agent::server::RunningAgent::statistics);
    drop(connection.loopback_agent);
    loop_result?;
    let walked = outcome?;

    let mut last = UiSnapshot::default();
    snapshot.copy_latest(&mut last);
    let truth = simulator.ground_truth();
    let round_trip = link.statistics().health.round_trip;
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
        agent_cycles: agent_statistics.map_or(0, |statistics| statistics.cycles),
        missed_cycles: agent_statistics.map_or(0, |statistics| statistics.missed_cycles),
        round_trip_p99_ms: round_trip.map(|trip| trip.p99.as_secs_f64() * 1e3),
        realtime: true,
    })
}

/// The scripted operator: wait for the link, arm, walk for `duration`, stand and disarm. Returns how long
/// the walk lasted.
fn operate(
    link: &link::BlockingStationLink,
    actions: &std::sync::mpsc::Sender<OperatorAction>,
    duration: Duration,
) -> Result<Duration, ConnectError> {
    let waiting = Instant::now();
    while link.control() != link::ControlState::Allowed {
        if waiting.elapsed() > LINK_TIMEOUT {
            return Err(format!("the loopback link did not come up within {LINK_TIMEOUT:?}").into());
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
