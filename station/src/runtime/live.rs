//! The live control loop: every 12 ms it takes the newest sensor frame from the link and the operator's
//! actions from the UI, steps the pure core, sends its commands and datagrams, records, and publishes a
//! snapshot for the UI. It never waits on the network: commands go to a sender thread, frames are read from
//! the link's latest-value slot.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender};
use std::time::{Duration, Instant};

use control::station::{OperatorEvent, Station, StepOutput, Tick};
use link::BlockingStationLink;
use link::ControlState;
use protocol::{AgentEvent, Command, Reply, SensorFrame, StationDatagram};

use super::live_pad::LivePad;
use super::snapshot_update::{apply_link, apply_step, describe_agent_event, entry_detail, push_event};
use agent::body::sim::{SimHandle, SimRequest};
use sim::Course;

use crate::ui::OperatorAction;
use crate::ui::events::Severity;
use crate::ui::telemetry::TerrainClass;
use crate::ui::terminal::SharedSnapshot;

/// The slope the `t` key puts under the simulated robot, degrees.
pub const LIVE_SLOPE_DEGREES: f64 = 4.0;

/// The push the `p` key gives the simulated robot, N·s (sideways, below the fall threshold of a stand).
pub const LIVE_PUSH_NEWTON_SECONDS: [f64; 3] = [0.0, 1.0, 0.0];

/// The control loop's period: one LoLA cycle.
pub const LOOP_PERIOD: Duration = Duration::from_millis(12);

/// How often the link's health goes to the recording (`/link/statistics`).
pub const LINK_RECORD_PERIOD: Duration = Duration::from_secs(1);

/// A command and what became of it, for the event log and the recorder.
pub type CommandOutcome = (Command, Result<Reply, String>);

/// Send commands in order on their own thread, so a slow reply never stalls the control loop.
pub fn spawn_command_sender(
    link: Arc<BlockingStationLink>,
    outcomes: Sender<CommandOutcome>,
) -> std::io::Result<(Sender<Command>, std::thread::JoinHandle<()>)> {
    let (commands, queue) = std::sync::mpsc::channel::<Command>();
    let handle = std::thread::Builder::new()
        .name("station-commands".into())
        .spawn(move || {
            for command in queue {
                let outcome = link.command(command.clone()).map_err(|error| error.to_string());
                if outcomes.send((command, outcome)).is_err() {
                    break;
                }
            }
        })?;
    Ok((commands, handle))
}

/// The operator's action as an input of the core, when it is one.
pub fn operator_event(action: &OperatorAction) -> Option<OperatorEvent> {
    Some(match action {
        OperatorAction::EmergencyStop => OperatorEvent::EmergencyStop,
        OperatorAction::Arm => OperatorEvent::Arm,
        OperatorAction::Disarm => OperatorEvent::Disarm,
        OperatorAction::Walk => OperatorEvent::Walk,
        OperatorAction::Stand => OperatorEvent::Stand,
        OperatorAction::ForceGait(tag) => OperatorEvent::ForceGait(*tag),
        OperatorAction::AutomaticGait => OperatorEvent::AutomaticGait,
        OperatorAction::LabelTerrain(label) => {
            OperatorEvent::LabelTerrain(label.map(crate::runtime::snapshot_update::terrain_of))
        }
        _ => return None,
    })
}

/// Everything the control loop runs on.
pub struct LiveLoop {
    /// The link.
    pub link: Arc<BlockingStationLink>,
    /// The core.
    pub station: Station,
    /// The UI's snapshot.
    pub snapshot: SharedSnapshot,
    /// Operator actions from the UI.
    pub actions: Receiver<OperatorAction>,
    /// Set when the UI has quit.
    pub stop: Arc<AtomicBool>,
    /// Live session recorder, if recording.
    pub recorder: Option<super::record::LiveRecorder>,
    /// The session metadata of every recording this loop starts: the robot's name (which also names
    /// the files) and, on the loopback simulator, its disturbances.
    pub session: logs::SessionInfo,
    /// The loopback simulator, for pushes, terrain changes and the ground truth display.
    pub simulator: Option<SimHandle>,
}

/// A control loop on its own thread, and the handles that drive and stop it.
pub struct RunningLoop {
    /// Operator actions for the loop.
    pub actions: Sender<OperatorAction>,
    stop: Arc<AtomicBool>,
    thread: std::thread::JoinHandle<std::io::Result<()>>,
}

impl RunningLoop {
    /// Stop the loop (it finishes its recording) and wait for it.
    pub fn stop(self) -> Result<(), String> {
        self.stop.store(true, Ordering::Relaxed);
        match self.thread.join() {
            Ok(result) => result.map_err(|error| format!("the control loop failed: {error}")),
            Err(_) => Err("the control loop panicked".to_owned()),
        }
    }
}

impl LiveLoop {
    /// Start the loop on its own thread (`station-control`).
    pub fn spawn(
        link: Arc<BlockingStationLink>,
        station: Station,
        snapshot: SharedSnapshot,
        recorder: Option<super::record::LiveRecorder>,
        session: logs::SessionInfo,
        simulator: Option<SimHandle>,
    ) -> std::io::Result<RunningLoop> {
        let (actions, received) = std::sync::mpsc::channel();
        let stop = Arc::new(AtomicBool::new(false));
        let control_loop = LiveLoop {
            link,
            station,
            snapshot,
            actions: received,
            stop: Arc::clone(&stop),
            recorder,
            session,
            simulator,
        };
        let thread = std::thread::Builder::new()
            .name("station-control".into())
            .spawn(move || control_loop.run())?;
        Ok(RunningLoop {
            actions,
            stop,
            thread,
        })
    }

    /// Run until `stop` is set.
    pub fn run(mut self) -> std::io::Result<()> {
        let (outcome_sender, outcomes) = std::sync::mpsc::channel();
        let (commands, sender_thread) = spawn_command_sender(Arc::clone(&self.link), outcome_sender)?;
        let started = Instant::now();
        let (mut pad, notices) = LivePad::start(started);
        let description = pad.describe();
        self.snapshot.update(|snapshot| {
            push_event(snapshot, Duration::ZERO, Severity::Info, description);
            for notice in notices {
                push_event(snapshot, Duration::ZERO, Severity::Warning, notice);
            }
        });
        let mut next_pad_record = Duration::ZERO;
        let mut output = StepOutput::default();
        let mut last_sequence = None;
        let mut events = Vec::new();
        let mut next = Instant::now();
        let mut next_link_record = Duration::ZERO;
        let mut recorded_link_state = None;
        let mut agent_events = self.link.inner().map(link::StationLink::subscribe_events);
        let mut recorded_events = 0;
        while !self.stop.load(Ordering::Relaxed) {
            let now = started.elapsed();
            let frame = self
                .link
                .latest_frame()
                .filter(|frame| Some(frame.sequence) != last_sequence);
            if let Some(frame) = &frame {
                last_sequence = Some(frame.sequence);
            }
            events.clear();
            let pad_step = pad.step(now);
            if pad_step.emergency_stop {
                // Before any operator key of this step, as Space is.
                events.push(OperatorEvent::EmergencyStop);
                self.snapshot.update(|snapshot| {
                    let text = "pad emergency stop: latched until disarm";
                    push_event(snapshot, now, Severity::Critical, text);
                });
            }
            let actions: Vec<OperatorAction> = self.actions.try_iter().collect();
            for action in actions {
                match operator_event(&action) {
                    Some(event) => {
                        if event == OperatorEvent::Disarm {
                            pad.reset_emergency_stop();
                        }
                        events.push(event);
                    }
                    None => self.runtime_action(&action, now, &mut pad),
                }
            }
            let tick = Tick {
                time: now,
                sensors: frame.as_ref(),
                demonstration: pad_step.demonstration,
                events: &events,
            };
            self.station.step(&tick, &mut output);
            self.send(&output, &commands, now);
            for (command, outcome) in outcomes.try_iter() {
                self.report_outcome(&command, &outcome, now);
            }
            if let Some(receiver) = agent_events.as_mut() {
                self.take_agent_events(receiver, now);
            }
            let statistics = self.link.statistics();
            // Read once: the simulator's truth is shown and recorded from the same value.
            let truth = self.simulator.as_ref().and_then(SimHandle::ground_truth);
            self.publish(frame.as_ref(), &output, now, &pad, &statistics, truth.as_ref());
            recorded_events = self.record_new_events(recorded_events);
            if let Some(recorder) = self.recorder.as_mut() {
                recorder.record_step(frame.as_ref(), &tick, &output);
                if let (Some(frame), Some(truth)) = (&frame, &truth) {
                    recorder.record_truth(truth, frame.sequence);
                }
                // Every step while a pad is connected; once a second otherwise, so the log shows none.
                if pad_step.sample.connected || now >= next_pad_record {
                    recorder.record_pad(now, &pad_step);
                    next_pad_record = now + LINK_RECORD_PERIOD;
                }
                // Once a second, and at once whenever the link goes up, is lost or comes back.
                if now >= next_link_record || Some(statistics.health.state) != recorded_link_state {
                    recorder.record_link(&statistics);
                    next_link_record = now + LINK_RECORD_PERIOD;
                    recorded_link_state = Some(statistics.health.state);
                }
            }
            next += LOOP_PERIOD;
            let pause = next.saturating_duration_since(Instant::now());
            if pause.is_zero() {
                next = Instant::now();
            }
            std::thread::sleep(pause);
        }
        drop(commands);
        let _ = sender_thread.join();
        if let Some(recorder) = self.recorder.take() {
            recorder.finish();
        }
        Ok(())
    }

    /// Show and record what the agent reported since the last step. Never blocks.
    fn take_agent_events(
        &mut self,
        receiver: &mut tokio::sync::broadcast::Receiver<AgentEvent>,
        now: Duration,
    ) {
        use tokio::sync::broadcast::error::TryRecvError;
        loop {
            let (severity, text) = match receiver.try_recv() {
                Ok(event) => {
                    if let Some(recorder) = self.recorder.as_mut() {
                        recorder.record_agent_event(&event);
                    }
                    describe_agent_event(&event)
                }
                Err(TryRecvError::Lagged(missed)) => (
                    Severity::Warning,
                    format!("{missed} agent events were missed (the station fell behind)"),
                ),
                Err(TryRecvError::Empty | TryRecvError::Closed) => return,
            };
            self.snapshot
                .update(|snapshot| push_event(snapshot, now, severity, text));
        }
    }

    /// Record on `/events` every event the operator was shown since `seen`; returns the new count.
    fn record_new_events(&mut self, seen: u64) -> u64 {
        let Some(recorder) = self.recorder.as_mut() else {
            return self.snapshot.read(|snapshot| snapshot.events.total());
        };
        self.snapshot.read(|snapshot| {
            for entry in snapshot.events.since(seen) {
                recorder.record_event(entry.severity, &entry.text);
            }
            snapshot.events.total()
        })
    }

    fn send(&mut self, output: &StepOutput, commands: &Sender<Command>, now: Duration) {
        let allowed = self.link.control() == ControlState::Allowed;
        for command in &output.commands {
            if !allowed {
                let text = format!(
                    "{command:?} not sent: the agent is not under control ({:?})",
                    self.link.control()
                );
                self.snapshot
                    .update(|snapshot| push_event(snapshot, now, Severity::Warning, text));
                continue;
            }
            if commands.send(command.clone()).is_err() {
                break;
            }
        }
        for datagram in &output.datagrams {
            // The link sends its own heartbeats, with the timing its round-trip statistics need.
            if matches!(datagram, StationDatagram::Correction { .. }) && allowed {
                let _ = self.link.send_datagram(datagram);
            }
        }
    }

    fn report_outcome(&mut self, command: &Command, outcome: &Result<Reply, String>, now: Duration) {
        let (severity, text) = match outcome {
            Ok(Reply::Ack { .. }) => (Severity::Info, format!("{} acknowledged", command_name(command))),
            Ok(Reply::Nack { reason, .. }) => (
                Severity::Warning,
                format!("{} refused: {reason:?}", command_name(command)),
            ),
            Err(error) => (
                Severity::Critical,
                format!("{} failed: {error}", command_name(command)),
            ),
        };
        self.snapshot
            .update(|snapshot| push_event(snapshot, now, severity, text));
        if let (Some(recorder), Ok(reply)) = (self.recorder.as_mut(), outcome) {
            recorder.record_reply(reply);
        }
    }

    fn runtime_action(&mut self, action: &OperatorAction, now: Duration, pad: &mut LivePad) {
        let text = match action {
            OperatorAction::CalibrationStarted => {
                pad.set_calibrating(true);
                "pad calibration: corrections paused".to_owned()
            }
            OperatorAction::CalibrationCancelled => {
                pad.set_calibrating(false);
                "pad calibration cancelled; the old calibration stays".to_owned()
            }
            OperatorAction::CalibrationFinished(calibration) => match pad.save_calibration(calibration) {
                Ok(text) => text,
                Err(error) => format!("pad calibration not saved: {error}"),
            },
            OperatorAction::ToggleRecording => match self.recorder.take() {
                Some(recorder) => {
                    let path = recorder.finish();
                    format!(
                        "recording stopped: {}",
                        path.map_or("failed".into(), |p| p.display().to_string())
                    )
                }
                None => {
                    match super::record::LiveRecorder::start_with(
                        None,
                        self.session.clone(),
                        self.station.config(),
                    ) {
                        Ok(recorder) => {
                            let text = format!("recording to {}", recorder.path().display());
                            self.recorder = Some(recorder);
                            text
                        }
                        Err(error) => format!("recording could not start: {error}"),
                    }
                }
            },
            OperatorAction::ChangeTerrain(terrain) => match &self.simulator {
                Some(simulator) => {
                    let course = match terrain {
                        TerrainClass::Flat => Course::flat(),
                        TerrainClass::Uphill => Course::slope(LIVE_SLOPE_DEGREES),
                        TerrainClass::Downhill => Course::slope(-LIVE_SLOPE_DEGREES),
                    };
                    simulator.request(SimRequest::SetCourse(course));
                    format!("simulator terrain set to {terrain:?}")
                }
                None => "terrain changes need the simulator".to_owned(),
            },
            OperatorAction::Push => match &self.simulator {
                Some(simulator) => {
                    simulator.request(SimRequest::Push(LIVE_PUSH_NEWTON_SECONDS));
                    format!(
                        "pushed the simulated robot ({} N·s sideways)",
                        LIVE_PUSH_NEWTON_SECONDS[1]
                    )
                }
                None => "pushes need the simulator".to_owned(),
            },
            other => format!("{other:?} is not available in live sessions yet"),
        };
        self.snapshot
            .update(|snapshot| push_event(snapshot, now, Severity::Info, text));
    }

    fn publish(
        &self,
        frame: Option<&SensorFrame>,
        output: &StepOutput,
        now: Duration,
        pad: &LivePad,
        statistics: &link::LinkStatistics,
        truth: Option<&sim::GroundTruth>,
    ) {
        let pad_status = pad.status();
        let robot = self.link.robot();
        let recording = self.recorder.as_ref().map(super::record::LiveRecorder::status);
        self.snapshot.update(|snapshot| {
            snapshot.session_time = now;
            apply_link(snapshot, statistics);
            if let Some(frame) = frame
                && snapshot.apply_frame(frame).is_err()
            {
                push_event(
                    snapshot,
                    now,
                    Severity::Warning,
                    "a sensor frame with a non-finite IMU value was ignored",
                );
            }
            let entry_before = snapshot.gait.entry;
            apply_step(snapshot, output, now);
            if snapshot.gait.entry != entry_before || snapshot.gait.entry_detail.is_empty() {
                snapshot.gait.entry_detail = entry_detail(&self.station.config().gaits, snapshot.gait.entry);
            }
            if let Some(truth) = truth {
                snapshot.terrain.ground_truth = Some(match truth.segment_kind {
                    sim::SegmentKind::Flat => TerrainClass::Flat,
                    sim::SegmentKind::Uphill => TerrainClass::Uphill,
                    sim::SegmentKind::Downhill => TerrainClass::Downhill,
                });
            }
            snapshot.recording = recording.unwrap_or_default();
            snapshot.pad = pad_status;
            if let Some(robot) = robot {
                snapshot.robot.body_id = robot.config.body_id;
            }
        });
    }
}

/// A short name for a command, for the event log.
pub fn command_name(command: &Command) -> &'static str {
    match command {
        Command::Arm => "arm",
        Command::Disarm => "disarm",
        Command::EmergencyStop => "emergency stop",
        Command::Relax => "relax",
        Command::SetWalkProgram(protocol::WalkProgram::Stand) => "stand",
        Command::SetWalkProgram(protocol::WalkProgram::Sit) => "sit",
        Command::SetWalkProgram(_) => "walk",
        Command::SwitchGait { .. } => "gait switch",
        Command::UploadPolicy(_) => "policy upload",
    }
}
