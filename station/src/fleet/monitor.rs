//! The fleet's links: one [`BlockingStationLink`] per configured robot, with this station's key and
//! pinned agents, sampled into the board's rows, and the fleet-wide emergency stop.
//!
//! Heartbeats come from the board's own loop ([`Fleet::tick`], 10 Hz), not from the links' network tasks
//! (`HeartbeatSource::Caller`, as for the usual view; docs/link.md "Health"): if the board stalls, every
//! robot's watchdog hears it. A robot operated in the usual view gets its heartbeats from that view's
//! control loop instead, so it is skipped here.
//!
//! [`Fleet::stop_all`] sends `EmergencyStop` to every robot at once, each on its own thread: the stop
//! never waits for a slow or dead robot, and each robot's row turns `LATCHED` only when its agent has
//! acknowledged the command *and* a frame from it shows the latch (`ArmState::EmergencyStopped`).

use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use link::{BlockingStationLink, ControlState, HeartbeatSource, Identity, LinkState, TrustStore};
use protocol::{AgentEvent, ArmState, Command, Reply, StationDatagram};
use tokio::sync::broadcast;

use super::RobotEntry;
use super::board::{BoardState, LinkCell, RobotRow, StopCell};
use super::recording::MonitorRecording;
use crate::runtime::snapshot_update::describe_agent_event;

/// How long a robot's stop may take before its row says it is not confirmed.
pub const STOP_CONFIRM_TIMEOUT: Duration = Duration::from_secs(2);

/// One robot of the fleet.
pub struct FleetRobot {
    /// Its inventory entry.
    pub entry: RobotEntry,
    /// Its link (shared with the usual view when the operator operates it).
    pub link: Arc<BlockingStationLink>,
    events: Option<broadcast::Receiver<AgentEvent>>,
    last_event: Option<String>,
    recording: Option<String>,
    monitor_recording: Option<MonitorRecording>,
}

impl std::fmt::Debug for FleetRobot {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter
            .debug_struct("FleetRobot")
            .field("name", &self.entry.name)
            .finish()
    }
}

/// Every robot's link, and the fleet stop's state.
#[derive(Debug)]
pub struct Fleet {
    robots: Vec<FleetRobot>,
    started: Instant,
    heartbeat_sequence: u64,
    stops: Arc<Mutex<Vec<StopCell>>>,
    stop_started: Option<Instant>,
}

impl Fleet {
    /// Start a link to every robot (returns at once; they connect in the background).
    pub fn connect(robots: &[RobotEntry], station: &Identity, trust: &TrustStore) -> Result<Self, String> {
        let mut fleet = Vec::with_capacity(robots.len());
        for entry in robots {
            let address = entry.agent_address()?;
            let mut settings = crate::link_client::station_settings(address, station.clone(), trust.clone());
            settings.heartbeats = HeartbeatSource::Caller;
            let link = BlockingStationLink::start(settings)
                .map_err(|error| format!("robot {}: {error}", entry.name))?;
            let events = link.inner().map(link::StationLink::subscribe_events);
            fleet.push(FleetRobot {
                entry: entry.clone(),
                link: Arc::new(link),
                events,
                last_event: None,
                recording: None,
                monitor_recording: None,
            });
        }
        let count = fleet.len();
        Ok(Fleet {
            robots: fleet,
            started: Instant::now(),
            heartbeat_sequence: 0,
            stops: Arc::new(Mutex::new(vec![StopCell::Idle; count])),
            stop_started: None,
        })
    }

    /// The robots.
    pub fn robots(&self) -> &[FleetRobot] {
        &self.robots
    }

    /// Start recording every robot to its own file, named after it, in `directory` (or the default log
    /// directory). A robot whose recording cannot start says why in its row; the others record anyway.
    pub fn start_recordings(&mut self, directory: Option<&Path>) {
        for robot in &mut self.robots {
            match MonitorRecording::start(&robot.entry.name, Arc::clone(&robot.link), directory) {
                Ok(recording) => {
                    robot.recording = Some(file_name(recording.file()));
                    robot.monitor_recording = Some(recording);
                }
                Err(error) => robot.recording = Some(format!("not recording: {error}")),
            }
        }
    }

    /// Finish every robot's recording: each file's path, or why it could not be finished.
    pub fn finish_recordings(&mut self) -> Vec<Result<PathBuf, String>> {
        self.robots
            .iter_mut()
            .filter_map(|robot| robot.monitor_recording.take())
            .map(MonitorRecording::finish)
            .collect()
    }

    /// Show robot `index`'s own recording in its row again (after the usual view had it).
    pub fn restore_recording(&mut self, index: usize) {
        if let Some(robot) = self.robots.get_mut(index) {
            robot.recording = robot
                .monitor_recording
                .as_ref()
                .map(|recording| file_name(recording.file()));
        }
    }

    /// Note the file robot `index` records to (shown in its row).
    pub fn set_recording(&mut self, index: usize, file: Option<String>) {
        if let Some(robot) = self.robots.get_mut(index) {
            robot.recording = file;
        }
    }

    /// One heartbeat to every robot but `operated` (call at 10 Hz from the board's loop).
    pub fn tick(&mut self, operated: Option<usize>) {
        self.heartbeat_sequence += 1;
        let station_time_ns = u64::try_from(self.started.elapsed().as_nanos()).unwrap_or(u64::MAX);
        let heartbeat = StationDatagram::Heartbeat {
            sequence: self.heartbeat_sequence,
            station_time_ns,
        };
        for (index, robot) in self.robots.iter().enumerate() {
            if let Some(recording) = &robot.monitor_recording {
                // The usual view records the operated robot, with the core's inputs and outputs.
                recording.set_paused(Some(index) == operated);
            }
            if Some(index) != operated {
                // A robot not connected refuses the datagram; the row already says so.
                let _ = robot.link.send_datagram(&heartbeat);
            }
        }
    }

    /// A board with a row per robot, nothing sampled yet.
    pub fn board(&self) -> BoardState {
        BoardState::new(self.robots.iter().map(|robot| {
            (
                robot.entry.name.clone(),
                format!("{}:{}", robot.entry.host, robot.entry.agent_port),
            )
        }))
    }

    /// Fill `board`'s rows from the links (never blocks for long: a few short locks per robot).
    pub fn sample(&mut self, board: &mut BoardState, operated: Option<usize>) {
        let stops = self.stops.lock().map(|stops| stops.clone()).unwrap_or_default();
        if let Some(started) = self.stop_started {
            board.fleet_stop_at = Some(started.saturating_duration_since(self.started));
        }
        for (index, robot) in self.robots.iter_mut().enumerate() {
            if let Some(events) = &mut robot.events {
                while let Ok(event) = events.try_recv() {
                    robot.last_event = Some(describe_agent_event(&event).1);
                }
            }
            let Some(row) = board.rows.get_mut(index) else {
                continue;
            };
            fill_row(row, robot);
            row.operated = Some(index) == operated;
            row.stop = stops.get(index).cloned().unwrap_or_default();
        }
    }

    /// Send the emergency stop to every robot at once; the rows follow each robot's acknowledgement.
    /// Returns at once.
    pub fn stop_all(&mut self) {
        let pressed = Instant::now();
        self.stop_started = Some(pressed);
        if let Ok(mut stops) = self.stops.lock() {
            stops.iter_mut().for_each(|stop| *stop = StopCell::Sent);
        }
        for (index, robot) in self.robots.iter().enumerate() {
            let link = Arc::clone(&robot.link);
            let stops = Arc::clone(&self.stops);
            let spawned = std::thread::Builder::new()
                .name(format!("fleet-stop-{}", robot.entry.name))
                .spawn(move || {
                    let outcome = stop_one(&link, pressed);
                    if let Ok(mut stops) = stops.lock()
                        && let Some(slot) = stops.get_mut(index)
                    {
                        *slot = outcome;
                    }
                });
            if let Err(error) = spawned
                && let Ok(mut stops) = self.stops.lock()
                && let Some(slot) = stops.get_mut(index)
            {
                *slot = StopCell::Failed(format!("no thread for the stop: {error}"));
            }
        }
    }

    /// Each robot's stop state, in order.
    pub fn stop_states(&self) -> Vec<StopCell> {
        self.stops.lock().map(|stops| stops.clone()).unwrap_or_default()
    }

    /// Time since the board started (for the board's own clock).
    pub fn elapsed(&self) -> Duration {
        self.started.elapsed()
    }
}

/// Deliver one robot's stop and wait until its frames show it latched.
fn stop_one(link: &BlockingStationLink, pressed: Instant) -> StopCell {
    match link.command(Command::EmergencyStop) {
        Ok(Reply::Ack { .. }) => {}
        Ok(Reply::Nack { reason, .. }) => return StopCell::Failed(format!("the agent refused it: {reason}")),
        Err(error) => return StopCell::Failed(format!("not delivered: {error}")),
    }
    let deadline = pressed + STOP_CONFIRM_TIMEOUT;
    loop {
        let latched = link
            .latest_frame()
            .is_some_and(|frame| frame.agent.arm == ArmState::EmergencyStopped);
        if latched {
            let after_ms = u64::try_from(pressed.elapsed().as_millis()).unwrap_or(u64::MAX);
            return StopCell::Latched { after_ms };
        }
        if Instant::now() >= deadline {
            return StopCell::Failed(format!(
                "acknowledged, but no frame showed the latch within {} s",
                STOP_CONFIRM_TIMEOUT.as_secs()
            ));
        }
        std::thread::sleep(Duration::from_millis(1));
    }
}

fn fill_row(row: &mut RobotRow, robot: &FleetRobot) {
    let statistics = robot.link.statistics();
    let health = &statistics.health;
    row.link = match (&statistics.control, statistics.connected, health.state) {
        (_, true, LinkState::Lost) => LinkCell::Lost,
        (ControlState::Allowed, true, _) => LinkCell::Up,
        (ControlState::ReadOnly { .. }, true, _) => LinkCell::ReadOnly,
        (ControlState::TelemetryOnly(_), true, _) => LinkCell::TelemetryOnly,
        _ => match &statistics.last_error {
            Some(error) => LinkCell::Down(format!("{error} (attempt {})", statistics.attempts)),
            None => LinkCell::Connecting,
        },
    };
    let ms = |duration: Duration| duration.as_secs_f64() * 1000.0;
    row.rtt_ms = health.round_trip.map(|trip| ms(trip.median));
    row.rtt_p99_ms = health.round_trip.map(|trip| ms(trip.p99));
    row.loss_percent = (health.frames_received > 0).then_some(health.frame_loss_percent);
    row.software = robot.link.agent_software();
    row.last_event.clone_from(&robot.last_event);
    row.recording.clone_from(&robot.recording);
    if let Some(frame) = robot.link.latest_frame() {
        row.battery_percent = Some(frame.battery.charge * 100.0);
        let temperatures = frame.temperature.to_lola_array();
        row.hottest = temperatures
            .iter()
            .enumerate()
            .filter(|(_, celsius)| celsius.is_finite())
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(joint, celsius)| {
                (
                    protocol::joints::JOINT_NAMES
                        .get(joint)
                        .copied()
                        .unwrap_or("?")
                        .to_owned(),
                    *celsius,
                )
            });
        row.arm = Some(frame.agent.arm);
        row.program = Some(frame.agent.program);
        row.fallen = frame.agent.fall_detected;
    }
}

fn file_name(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |name| name.to_string_lossy().into_owned(),
    )
}
