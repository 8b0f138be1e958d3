//! Review mode (`station --replay FILE`): the operator UI on a recorded MCAP log instead of a robot.
//!
//! Opening a log makes one pass over its decision topics (step inputs and outputs, ground truth, agent
//! events, `/events`) to build the timeline, the event log, the gait switches and the per-phase terrain
//! strip, none of which need the sensor frames. A snapshot at a position then reads only the sensor frames
//! of the last [`SENSOR_WINDOW`] before it (enough to fill the IMU history), so a seek costs one small
//! window; while playing, only the frames since the previous position are read. The review loop runs on
//! its own thread, like the live control loop, and publishes snapshots the UI renders.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};

use control::station::{OperatorEvent, SwitchCause};
use logs::{LogIndex, LogLevel, LogsError, RecordedMessage};
use protocol::{AgentEvent, GaitTag, Reply, SensorFrame};

use super::snapshot_update::class_of;
use crate::topics::{
    GroundTruthRecord, LinkStatisticsRecord, StepInputRecord, StepOutputRecord, TerrainLabel, Topics,
};
use crate::ui::events::{EVENT_LOG_CAPACITY, EventEntry, Severity};
use crate::ui::review::{ReviewStatus, TimelineEvent, TimelineKind};
use crate::ui::snapshot::{LinkState, RobotKind};
use crate::ui::telemetry::{
    GAIT_SWITCH_CAPACITY, GaitSelection, GaitSwitch, PHASE_STRIP_CAPACITY, PhaseDecision, TerrainClass,
    TerrainEstimate,
};
use crate::ui::{OperatorAction, Seek, SharedSnapshot, UiSnapshot};

/// Sensor frames read before the position: the IMU history holds 256 samples, 3.1 s at the LoLA cycle.
pub const SENSOR_WINDOW: Duration = Duration::from_millis(3_500);

/// How often the review loop advances and publishes, about the UI's frame rate.
pub const REVIEW_PERIOD: Duration = Duration::from_millis(33);

/// No sensor frame for this long at the position shows the link as lost, as it was live.
const LINK_LOST_AFTER: Duration = Duration::from_millis(3_500);

/// Two fall marks closer than this are one fall (the agent's event and the simulator's truth).
const SAME_FALL: Duration = Duration::from_secs(1);

/// Why a log cannot be reviewed.
#[derive(Debug, thiserror::Error)]
pub enum ReviewError {
    /// The log was not finished; it must be recovered first.
    #[error(
        "{path} was not finished (a crash or a kill): recover it with `station logs recover {path}` and review the recovered copy"
    )]
    Unfinished {
        /// The log.
        path: String,
    },
    /// Reading or decoding failed.
    #[error("review of {path}: {source}")]
    Read {
        /// The log.
        path: PathBuf,
        /// What failed.
        source: LogsError,
    },
}

/// What the whole log says, gathered once when it is opened, in time order.
#[derive(Debug, Default)]
struct Overview {
    timeline: Vec<TimelineEvent>,
    events: Vec<EventEntry>,
    switches: Vec<GaitSwitch>,
    phases: Vec<(Duration, PhaseDecision, TerrainEstimate)>,
    /// Every change of the wanted gait or its selection.
    gaits: Vec<(Duration, GaitTag, GaitSelection)>,
    /// Every change of the simulator's terrain under the robot.
    truths: Vec<(Duration, TerrainClass)>,
    /// The recorded link health.
    links: Vec<RecordedLink>,
}

/// The link health recorded at one time.
#[derive(Debug, Clone, Copy)]
struct RecordedLink {
    at: Duration,
    /// Round-trip median and p99.
    round_trip: Option<(Duration, Duration)>,
    /// Frame loss, as a fraction.
    loss: f32,
}

/// A log opened for review, with a play position and a snapshot at it.
pub struct ReviewPlayer {
    index: LogIndex,
    path: PathBuf,
    start_unix_ns: u64,
    duration: Duration,
    /// Empty until the survey thread has read the whole log ([`ReviewPlayer::poll_timeline`]).
    overview: Overview,
    /// The survey thread's answer, while it works.
    building: Option<Receiver<Result<Overview, LogsError>>>,
    /// Why the timeline could not be built, if it could not.
    survey_error: Option<String>,
    /// Tells the survey thread to stop early (the player was dropped).
    cancel_survey: Arc<AtomicBool>,
    simulator: bool,
    snapshot: UiSnapshot,
    /// Log time the sensor frames in `snapshot` reach up to.
    built: Option<Duration>,
    /// Log time of the latest sensor frame applied.
    last_frame: Option<Duration>,
    position: Duration,
    speed: f64,
    paused: bool,
}

impl ReviewPlayer {
    /// Open a finished log (or a split session: its directory, a part, or its name) and show its start,
    /// paused at real-time speed. Opening reads only the summaries and the first sensor window; the
    /// timeline, event log and terrain strip need one pass over the whole log, which a thread of its own
    /// makes meanwhile (an hour of log takes seconds): [`ReviewPlayer::poll_timeline`] takes it in,
    /// [`ReviewPlayer::wait_for_timeline`] waits for it.
    pub fn open(path: &Path) -> Result<ReviewPlayer, ReviewError> {
        let read_error = |source| ReviewError::Read {
            path: path.to_owned(),
            source,
        };
        let index = LogIndex::open(path).map_err(|error| match error {
            LogsError::Unfinished { .. } => ReviewError::Unfinished {
                path: path.display().to_string(),
            },
            other => read_error(other),
        })?;
        let start_unix_ns = index.start_unix_ns();
        let duration = Duration::from_nanos(index.end_unix_ns().saturating_sub(start_unix_ns));
        let topics = Topics::default();
        let simulator = index
            .topics()
            .iter()
            .any(|topic| topic.topic == topics.ground_truth.name());
        let mut survey_index = LogIndex::open(path).map_err(read_error)?;
        let (answer, building) = std::sync::mpsc::sync_channel(1);
        let cancel_survey = Arc::new(AtomicBool::new(false));
        let cancel = Arc::clone(&cancel_survey);
        std::thread::Builder::new()
            .name("review-survey".into())
            .spawn(move || {
                // The player may be gone by the time the survey ends; nobody is left to tell then.
                let _ = answer.send(survey(&mut survey_index, start_unix_ns, &cancel));
            })
            .map_err(|source| {
                read_error(LogsError::Thread {
                    path: path.to_owned(),
                    source,
                })
            })?;
        let mut player = ReviewPlayer {
            index,
            path: path.to_owned(),
            start_unix_ns,
            duration,
            overview: Overview::default(),
            building: Some(building),
            survey_error: None,
            cancel_survey,
            simulator,
            snapshot: UiSnapshot::default(),
            built: None,
            last_frame: None,
            position: Duration::ZERO,
            speed: 1.0,
            paused: true,
        };
        player.seek_to(Duration::ZERO).map_err(read_error)?;
        Ok(player)
    }

    /// Length of the log.
    pub fn duration(&self) -> Duration {
        self.duration
    }

    /// Whether the timeline (and the event log and terrain strip) has been built.
    pub fn timeline_ready(&self) -> bool {
        self.building.is_none()
    }

    /// Take in the survey thread's timeline if it has finished; true if the snapshot changed.
    pub fn poll_timeline(&mut self) -> bool {
        let Some(building) = &self.building else {
            return false;
        };
        match building.try_recv() {
            Ok(outcome) => self.install(outcome),
            Err(std::sync::mpsc::TryRecvError::Empty) => return false,
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                self.install(Err(LogsError::Stopped {
                    path: self.path.clone(),
                    reason: "the survey thread ended without an answer".into(),
                }));
            }
        }
        true
    }

    /// Wait up to `timeout` for the timeline; an error if reading the log for it failed or took longer.
    pub fn wait_for_timeline(&mut self, timeout: Duration) -> Result<(), String> {
        if let Some(building) = &self.building {
            let outcome = building.recv_timeout(timeout).map_err(|_| {
                format!(
                    "the timeline of {} was not built within {timeout:?}",
                    self.path.display()
                )
            })?;
            self.install(outcome);
        }
        match &self.survey_error {
            Some(error) => Err(error.clone()),
            None => Ok(()),
        }
    }

    fn install(&mut self, outcome: Result<Overview, LogsError>) {
        self.building = None;
        match outcome {
            Ok(overview) => self.overview = overview,
            Err(error) => self.survey_error = Some(format!("the timeline could not be built: {error}")),
        }
        self.fill_from_overview();
    }

    /// The timeline marks, in time order.
    pub fn timeline(&self) -> &[TimelineEvent] {
        &self.overview.timeline
    }

    /// The current play position from the start of the log.
    pub fn position(&self) -> Duration {
        self.position
    }

    /// The snapshot at the current position.
    pub fn snapshot(&self) -> &UiSnapshot {
        &self.snapshot
    }

    /// Move to `position` (clamped to the log) and rebuild the snapshot there from a fresh window.
    pub fn seek_to(&mut self, position: Duration) -> Result<(), LogsError> {
        self.position = position.min(self.duration);
        self.snapshot = UiSnapshot::default();
        self.built = None;
        self.last_frame = None;
        self.refresh()
    }

    /// Take one operator action. Live-only actions are ignored (the UI already told the operator).
    pub fn handle(&mut self, action: &OperatorAction) -> Result<(), LogsError> {
        match action {
            OperatorAction::PlayPause => {
                // Playing from the end would stop at once: start again from the beginning.
                if self.paused && self.position >= self.duration {
                    self.seek_to(Duration::ZERO)?;
                }
                self.paused = !self.paused;
                self.refresh()
            }
            OperatorAction::Speed(speed) if speed.is_finite() && *speed > 0.0 => {
                self.speed = *speed;
                self.refresh()
            }
            OperatorAction::Seek(seek) => {
                let target = match seek {
                    Seek::Backward(step) => self.position.saturating_sub(*step),
                    Seek::Forward(step) => self.position.saturating_add(*step),
                    Seek::PreviousEvent => self
                        .timeline()
                        .iter()
                        .rev()
                        .map(|event| event.at)
                        .find(|at| *at + Duration::from_millis(500) < self.position)
                        .unwrap_or(Duration::ZERO),
                    Seek::NextEvent => self
                        .timeline()
                        .iter()
                        .map(|event| event.at)
                        .find(|at| *at > self.position)
                        .unwrap_or(self.duration),
                    Seek::Start => Duration::ZERO,
                    Seek::End => self.duration,
                    Seek::Tenths(tenths) => self.duration.mul_f64(f64::from((*tenths).min(10)) / 10.0),
                    Seek::FrameBackward | Seek::FrameForward => {
                        self.paused = true;
                        let forward = *seek == Seek::FrameForward;
                        match self.neighbour_frame(forward)? {
                            Some(at) => at,
                            None => return self.refresh(),
                        }
                    }
                };
                self.seek_to(target)
            }
            _ => Ok(()),
        }
    }

    /// The log time of the sensor frame just before (or after) the position, if there is one.
    fn neighbour_frame(&mut self, forward: bool) -> Result<Option<Duration>, LogsError> {
        let sensors = Topics::default().sensors;
        let position = self.unix_ns(self.position);
        let found = if forward {
            // A frame comes every 12 ms; a second is plenty to find the next one, even after a gap.
            let mut found = None;
            let mut from = position.saturating_add(1);
            let end = self.unix_ns(self.duration).saturating_add(1);
            while found.is_none() && from < end {
                let to = from.saturating_add(1_000_000_000).min(end);
                found = match self.index.topic_between(sensors.name(), from, to) {
                    Ok(frames) => frames.first().map(|frame| frame.log_time_unix_ns),
                    Err(LogsError::UnknownTopic { .. }) => return Ok(None),
                    Err(error) => return Err(error),
                };
                from = to;
            }
            found
        } else {
            match self.index.latest_at(sensors.name(), position.saturating_sub(1)) {
                Ok(frame) => frame.map(|frame| frame.log_time_unix_ns),
                Err(LogsError::UnknownTopic { .. }) => None,
                Err(error) => return Err(error),
            }
        };
        Ok(found.map(|unix_ns| self.log_time(unix_ns)))
    }

    /// Let `elapsed` wall time pass: when playing, the position moves by `elapsed × speed`, stopping (and
    /// pausing) at the end of the log.
    pub fn advance(&mut self, elapsed: Duration) -> Result<(), LogsError> {
        if self.paused {
            return Ok(());
        }
        let target = self.position.saturating_add(elapsed.mul_f64(self.speed));
        if target >= self.duration {
            self.paused = true;
        }
        self.position = target.min(self.duration);
        self.refresh()
    }

    /// Bring the snapshot to the position: the sensor frames since the last build (or a fresh window),
    /// then everything gathered at open time up to the position.
    fn refresh(&mut self) -> Result<(), LogsError> {
        let window_start = self.position.saturating_sub(SENSOR_WINDOW);
        let from = match self.built {
            Some(built) if built <= self.position && built >= window_start => built + Duration::from_nanos(1),
            _ => {
                self.snapshot = UiSnapshot::default();
                self.last_frame = None;
                window_start
            }
        };
        let sensors = Topics::default().sensors;
        let frames = match self.index.topic_between(
            sensors.name(),
            self.unix_ns(from),
            self.unix_ns(self.position).saturating_add(1),
        ) {
            Ok(frames) => frames,
            // A log without sensor frames still has a timeline worth seeing.
            Err(LogsError::UnknownTopic { .. }) => Vec::new(),
            Err(error) => return Err(error),
        };
        for message in &frames {
            self.apply_sensor_message(message)?;
        }
        self.built = Some(self.position);
        self.fill_from_overview();
        Ok(())
    }

    fn apply_sensor_message(&mut self, message: &RecordedMessage) -> Result<(), LogsError> {
        let frame: SensorFrame = message.decode()?;
        let at = self.log_time(message.log_time_unix_ns);
        if self.snapshot.apply_frame(&frame).is_ok() {
            self.last_frame = Some(at);
        }
        Ok(())
    }

    fn fill_from_overview(&mut self) {
        let position = self.position;
        let overview = &self.overview;
        let snapshot = &mut self.snapshot;
        snapshot.session_time = position;
        if self.simulator {
            snapshot.robot.kind = RobotKind::Simulator;
        }
        let since_last_frame = self.last_frame.map(|at| position.saturating_sub(at));
        snapshot.link.since_last_frame = since_last_frame;
        snapshot.link.state = match since_last_frame {
            Some(since) if since < LINK_LOST_AFTER => LinkState::Connected,
            Some(_) => LinkState::Lost,
            None => LinkState::Connecting,
        };
        if let Some(link) = until(&overview.links, position, |link| link.at).last() {
            snapshot.link.round_trip_median = link.round_trip.map(|trip| trip.0);
            snapshot.link.round_trip_p99 = link.round_trip.map(|trip| trip.1);
            snapshot.link.loss_fraction = link.loss;
        }

        let events = until(&overview.events, position, |entry| entry.at);
        snapshot.events = Default::default();
        for entry in tail(events, EVENT_LOG_CAPACITY) {
            snapshot.events.push(entry.at, entry.severity, entry.text.clone());
        }
        let switches = until(&overview.switches, position, |switch| switch.at);
        snapshot.gait.switches = Default::default();
        for switch in tail(switches, GAIT_SWITCH_CAPACITY) {
            snapshot.gait.switches.push(*switch);
        }
        let phases = until(&overview.phases, position, |phase| phase.0);
        snapshot.terrain.phases = Default::default();
        for (_, decision, _) in tail(phases, PHASE_STRIP_CAPACITY) {
            snapshot.terrain.phases.push(*decision);
        }
        snapshot.terrain.estimate = phases.last().map(|phase| phase.2);
        let gait = until(&overview.gaits, position, |gait| gait.0).last();
        snapshot.gait.entry = gait.map_or(GaitTag::None, |gait| gait.1);
        snapshot.gait.selection = gait.map_or(GaitSelection::Automatic, |gait| gait.2);
        snapshot.terrain.ground_truth = until(&overview.truths, position, |truth| truth.0)
            .last()
            .map(|truth| truth.1);
        if let Some(error) = &self.survey_error {
            snapshot.events.push(position, Severity::Critical, error.clone());
        }
        snapshot.review = Some(ReviewStatus {
            file: self.path.clone(),
            position,
            duration: self.duration,
            speed: self.speed,
            paused: self.paused,
            events: overview.timeline.clone(),
            timeline_ready: self.building.is_none(),
        });
    }

    fn unix_ns(&self, position: Duration) -> u64 {
        self.start_unix_ns
            .saturating_add(u64::try_from(position.as_nanos()).unwrap_or(u64::MAX))
    }

    fn log_time(&self, unix_ns: u64) -> Duration {
        Duration::from_nanos(unix_ns.saturating_sub(self.start_unix_ns))
    }
}

impl Drop for ReviewPlayer {
    fn drop(&mut self) {
        self.cancel_survey.store(true, Ordering::Relaxed);
    }
}

/// The items at or before `position` of a time-ordered list.
fn until<T>(items: &[T], position: Duration, time: impl Fn(&T) -> Duration) -> &[T] {
    &items[..items.partition_point(|item| time(item) <= position)]
}

fn tail<T>(items: &[T], count: usize) -> &[T] {
    &items[items.len().saturating_sub(count)..]
}

/// One pass over the decision topics of the whole log.
fn survey(index: &mut LogIndex, start_unix_ns: u64, cancel: &AtomicBool) -> Result<Overview, LogsError> {
    let topics = Topics::default();
    let mut overview = Overview::default();
    let mut gait = (GaitTag::None, GaitSelection::Automatic);
    let mut demonstrating = false;
    let mut fallen = false;
    let mut pushes = 0_u32;
    let mut last_fall: Option<Duration> = None;
    let mut mark_fall = |overview: &mut Overview, at: Duration| {
        if last_fall.is_none_or(|previous| at.saturating_sub(previous) > SAME_FALL) {
            overview.timeline.push(TimelineEvent {
                at,
                kind: TimelineKind::Fall,
            });
            overview
                .events
                .push(entry(at, Severity::Critical, "the robot fell".into()));
        }
        last_fall = Some(at);
    };
    // A message that does not decode as its topic's type (a log from another version, or another tool's
    // topic of the same name) is skipped and counted: one odd message must not cost the whole timeline.
    let mut skipped = 0_u64;
    macro_rules! decode_or_skip {
        ($message:expr) => {
            match $message.decode() {
                Ok(value) => value,
                Err(_) => {
                    skipped += 1;
                    continue;
                }
            }
        };
        ($message:expr, $type:ty) => {
            match $message.decode::<$type>() {
                Ok(value) => value,
                Err(_) => {
                    skipped += 1;
                    continue;
                }
            }
        };
    }
    for message in index.replay() {
        if cancel.load(Ordering::Relaxed) {
            break;
        }
        let message = message?;
        let at = Duration::from_nanos(message.log_time_unix_ns.saturating_sub(start_unix_ns));
        let topic = message.topic.as_ref();
        if topic == topics.outputs.name() {
            let output: StepOutputRecord = decode_or_skip!(message);
            let mut selection = gait.1;
            if let Some(switch) = &output.gait_switch {
                overview.timeline.push(mark(at, TimelineKind::GaitSwitch));
                let reason = super::snapshot_update::switch_reason(switch.reason, output.terrain.as_ref());
                // Worded as a lockstep session's `/events` words it, so that the two copies of one switch merge below.
                let text = format!("station: gait switched to {} ({})", switch.gait, switch.reason);
                overview.events.push(entry(at, Severity::Info, text));
                overview.switches.push(GaitSwitch {
                    at,
                    from: gait.0,
                    to: switch.gait,
                    reason,
                });
                if switch.reason == SwitchCause::Operator {
                    selection = GaitSelection::Forced(switch.gait);
                }
            }
            if let Some(estimate) = &output.terrain {
                if estimate.switched {
                    overview.timeline.push(mark(at, TimelineKind::TerrainChange));
                    let text = format!(
                        "terrain decision: {} ({:.0}%)",
                        class_of(estimate.decision).label(),
                        estimate.confidence * 100.0
                    );
                    overview.events.push(entry(at, Severity::Info, text));
                }
                let truth = overview.truths.last().map(|truth| truth.1);
                overview.phases.push((
                    at,
                    PhaseDecision {
                        estimate: class_of(estimate.terrain),
                        ground_truth: truth,
                    },
                    TerrainEstimate {
                        class: class_of(estimate.decision),
                        confidence: estimate.confidence as f32,
                    },
                ));
            }
            if (output.gait, selection) != gait {
                gait = (output.gait, selection);
                overview.gaits.push((at, gait.0, gait.1));
            }
        } else if topic == topics.inputs.name() {
            let input: StepInputRecord = decode_or_skip!(message);
            for event in &input.events {
                survey_operator_event(&mut overview, &mut gait, at, event);
            }
            if input.demonstration.is_some() && !demonstrating {
                overview.timeline.push(mark(at, TimelineKind::Demonstration));
                overview
                    .events
                    .push(entry(at, Severity::Info, "demonstration started".into()));
            }
            demonstrating = input.demonstration.is_some();
        } else if topic == topics.ground_truth.name() {
            let truth: GroundTruthRecord = decode_or_skip!(message);
            let terrain = match truth.terrain {
                TerrainLabel::Uphill => TerrainClass::Uphill,
                TerrainLabel::Flat => TerrainClass::Flat,
                TerrainLabel::Downhill => TerrainClass::Downhill,
            };
            if overview.truths.last().map(|truth| truth.1) != Some(terrain) {
                // The course's first segment is where the log starts, not a change.
                if !overview.truths.is_empty() {
                    overview.timeline.push(mark(at, TimelineKind::TrueTerrain));
                    let text = format!("true terrain: {}", terrain.label());
                    overview.events.push(entry(at, Severity::Info, text));
                }
                overview.truths.push((at, terrain));
            }
            // The push's own line is in `/events` (the simulator's), so only the mark is added here.
            if truth.pushes > pushes {
                overview.timeline.push(mark(at, TimelineKind::Push));
            }
            pushes = truth.pushes;
            if truth.fallen && !fallen {
                mark_fall(&mut overview, at);
            }
            fallen = truth.fallen;
        } else if topic == topics.link.name() {
            let link: LinkStatisticsRecord = decode_or_skip!(message);
            let round_trip = link.round_trip_ms.map(|trip| {
                let duration = |ms: f64| Duration::from_secs_f64(ms.max(0.0) / 1e3);
                (duration(trip.median), duration(trip.p99))
            });
            let loss = (link.frame_loss_percent / 100.0).clamp(0.0, 1.0) as f32;
            overview.links.push(RecordedLink { at, round_trip, loss });
        } else if topic == topics.agent_events.name() {
            let event: AgentEvent = decode_or_skip!(message);
            if matches!(event, AgentEvent::Fall { .. }) {
                mark_fall(&mut overview, at);
            } else {
                let (severity, text) = super::snapshot_update::describe_agent_event(&event);
                overview.events.push(entry(at, severity, text));
            }
        } else if topic == topics.replies.name() {
            if let Reply::Nack { id, reason } = decode_or_skip!(message, Reply) {
                let text = format!("command {id} refused: {reason}");
                overview.events.push(entry(at, Severity::Warning, text));
            }
        } else if topic == logs::EVENTS_TOPIC {
            let event: logs::LogEvent = decode_or_skip!(message);
            let severity = match event.level {
                LogLevel::Error | LogLevel::Fatal => Severity::Critical,
                LogLevel::Warning => Severity::Warning,
                _ => Severity::Info,
            };
            let text = format!("{}: {}", event.name, event.message);
            overview.events.push(entry(at, severity, text));
        }
    }
    if skipped > 0 {
        let text = format!("{skipped} recorded messages could not be read and are not on the timeline");
        overview
            .events
            .push(entry(Duration::ZERO, Severity::Warning, text));
    }
    // Marks from different topics at one time may arrive out of order; the view wants time order.
    overview.timeline.sort_by_key(|event| event.at);
    overview.events.sort_by_key(|event| event.at);
    // A lockstep session's `/events` already tell its operator events and gait switches, in the same words
    // as the lines made here from the decision topics: one line each.
    let mut told = std::collections::HashSet::new();
    overview
        .events
        .retain(|event| told.insert((event.at, event.text.clone())));
    Ok(overview)
}

fn survey_operator_event(
    overview: &mut Overview,
    gait: &mut (GaitTag, GaitSelection),
    at: Duration,
    event: &OperatorEvent,
) {
    let severity = match event {
        OperatorEvent::EmergencyStop => {
            overview.timeline.push(mark(at, TimelineKind::EmergencyStop));
            Severity::Critical
        }
        OperatorEvent::ForceGait(tag) => {
            gait.1 = GaitSelection::Forced(*tag);
            Severity::Info
        }
        OperatorEvent::AutomaticGait => {
            gait.1 = GaitSelection::Automatic;
            Severity::Info
        }
        _ => Severity::Info,
    };
    overview
        .events
        .push(entry(at, severity, format!("operator: {event}")));
}

fn mark(at: Duration, kind: TimelineKind) -> TimelineEvent {
    TimelineEvent { at, kind }
}

fn entry(at: Duration, severity: Severity, text: String) -> EventEntry {
    EventEntry { at, severity, text }
}

/// The review loop: advances the player in wall time and publishes its snapshot until `stop` is set.
pub struct ReviewLoop {
    /// The opened log.
    pub player: ReviewPlayer,
    /// The UI's snapshot.
    pub snapshot: SharedSnapshot,
    /// Operator actions from the UI.
    pub actions: Receiver<OperatorAction>,
    /// Set when the UI has quit.
    pub stop: Arc<AtomicBool>,
}

impl ReviewLoop {
    /// Run until `stop` is set. A read error mid-review is shown in the event log and pauses playback;
    /// it never ends the session.
    pub fn run(mut self) {
        let mut previous = Instant::now();
        self.snapshot.publish(self.player.snapshot().clone());
        while !self.stop.load(Ordering::Relaxed) {
            let actions: Vec<OperatorAction> = self.actions.try_iter().collect();
            let before = (self.player.position, self.player.paused);
            let surveyed = self.player.poll_timeline();
            let mut outcome = Ok(());
            for action in &actions {
                outcome = outcome.and(self.player.handle(action));
            }
            let now = Instant::now();
            outcome = outcome.and(self.player.advance(now.saturating_duration_since(previous)));
            previous = now;
            let failed = outcome.is_err();
            if let Err(error) = outcome {
                self.player.paused = true;
                let at = self.player.position;
                self.player.fill_from_overview();
                self.player
                    .snapshot
                    .events
                    .push(at, Severity::Critical, format!("review paused: {error}"));
            }
            let moved = before != (self.player.position, self.player.paused);
            if !actions.is_empty() || moved || failed || surveyed {
                self.snapshot.publish(self.player.snapshot().clone());
            }
            std::thread::sleep(REVIEW_PERIOD);
        }
    }
}

/// `station --replay FILE`: the operator UI on a recorded log.
pub fn review_session(path: &Path) -> crate::commands::CommandResult {
    let player = ReviewPlayer::open(path)?;
    let snapshot = SharedSnapshot::new(player.snapshot().clone());
    let (actions, received) = std::sync::mpsc::channel();
    let stop = Arc::new(AtomicBool::new(false));
    let review_loop = ReviewLoop {
        player,
        snapshot: snapshot.clone(),
        actions: received,
        stop: Arc::clone(&stop),
    };
    let review_thread = std::thread::Builder::new()
        .name("station-review".into())
        .spawn(move || review_loop.run())?;
    let bindings = crate::ui::load_bindings_or_default(crate::ui::default_config_path().as_deref());
    let ui_result = crate::ui::run(snapshot, actions, bindings);
    stop.store(true, Ordering::Relaxed);
    review_thread.join().map_err(|_| "the review loop panicked")?;
    ui_result?;
    Ok(std::process::ExitCode::SUCCESS)
}
