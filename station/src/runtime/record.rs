//! Recording a live session: a recorder thread behind a bounded queue that never blocks the control loop
//! (a full queue drops and counts), stamped with the station's monotonic clock anchored to Unix time.

use std::path::{Path, PathBuf};
use std::time::SystemTime;

use control::station::{StepOutput, Tick};
use logs::recorder::{MessageTime, RecorderOptions};
use logs::{LogsError, MonotonicClock, PublishTimeMapper, Recorder, SessionInfo};
use protocol::{Reply, SensorFrame};

use crate::topics::{
    LinkStatisticsRecord, PadSampleRecord, StepInputRecord, StepOutputRecord, StickValues, Topics,
};
use crate::ui::snapshot::RecordingStatus;

/// The live recorder.
pub struct LiveRecorder {
    recorder: Recorder,
    topics: Topics,
    publish_times: PublishTimeMapper,
}

/// The metadata of a live session: the robot's name (which names the files), and on the loopback
/// simulator its seed and disturbances, because they change what the operator and the policies face.
pub fn live_session(robot: &str, loopback: Option<(u64, &sim::DisturbanceConfig)>) -> SessionInfo {
    let mut session = SessionInfo::new("live", robot);
    if let Some((seed, disturbances)) = loopback {
        session = session.with_seed(seed);
        crate::commands::disturbances::DisturbanceRecord::note_in(disturbances, &mut session);
    }
    session
}

impl LiveRecorder {
    /// Start recording to `path`, or to a new file in the default log directory named after the date,
    /// time, `robot` and mode, beginning with the station's configuration so replay can rebuild the same
    /// core. Until it is finished, a SIGINT or SIGTERM finishes it.
    pub fn start(
        path: Option<&Path>,
        robot: &str,
        config: &control::station::StationConfig,
    ) -> Result<LiveRecorder, LogsError> {
        LiveRecorder::start_with(path, SessionInfo::new("live", robot), config)
    }

    /// The same, with the session's metadata given (say, the loopback simulator's disturbances).
    pub fn start_with(
        path: Option<&Path>,
        session: SessionInfo,
        config: &control::station::StationConfig,
    ) -> Result<LiveRecorder, LogsError> {
        let path = match path {
            Some(path) => path.to_owned(),
            None => logs::default_log_path(&session, SystemTime::now())?,
        };
        let recorder = Recorder::create(&path, &session, RecorderOptions::default(), MonotonicClock::new())?;
        let topics = Topics::default();
        recorder.try_record(&topics.config, config);
        if let Some(file) = crate::topics::config_as_loaded_file(config) {
            recorder.record_loaded_file(&file)?;
        }
        super::signals::set_current_recording(Some(recorder.finish_handle()));
        Ok(LiveRecorder {
            recorder,
            topics,
            publish_times: PublishTimeMapper::new(),
        })
    }

    /// A handle that finishes the file from another thread (the signal handler).
    pub fn finish_handle(&self) -> logs::FinishHandle {
        self.recorder.finish_handle()
    }

    /// The file.
    pub fn path(&self) -> &Path {
        self.recorder.path()
    }

    /// What the header shows.
    pub fn status(&self) -> RecordingStatus {
        let stats = self.recorder.stats();
        RecordingStatus {
            file: Some(self.recorder.path().to_owned()),
            bytes: std::fs::metadata(self.recorder.path())
                .map(|m| m.len())
                .unwrap_or(0),
            dropped_messages: stats.dropped_queue_full + stats.dropped_stopped,
            alert: self.recorder.alert().map(|alert| format!("{alert:?}")),
        }
    }

    /// Record one control-loop step. Never blocks.
    pub fn record_step(&mut self, frame: Option<&SensorFrame>, tick: &Tick<'_>, output: &StepOutput) {
        let now = self.recorder.now_unix_ns();
        if let Some(frame) = frame {
            let time = MessageTime {
                log_time_unix_ns: now,
                publish_time_unix_ns: self.publish_times.map(frame.robot_time_ns, now),
                sequence: (frame.sequence & u64::from(u32::MAX)) as u32,
            };
            self.recorder.try_record_at(&self.topics.sensors, frame, time);
        }
        let time_ns = u64::try_from(tick.time.as_nanos()).unwrap_or(u64::MAX);
        // Every tick, even an empty one: the core schedules heartbeats and keep-alives from tick times, so
        // replay needs them all to recompute the same outputs.
        {
            let input = StepInputRecord {
                time_ns,
                sensor_sequence: frame.map(|frame| frame.sequence),
                demonstration: tick.demonstration,
                events: tick.events.to_vec(),
            };
            self.recorder.try_record(&self.topics.inputs, &input);
        }
        {
            let record = StepOutputRecord::from_output(time_ns, output);
            self.recorder.try_record(&self.topics.outputs, &record);
        }
    }

    /// Record the link's health (once a second is enough: its figures are windowed already).
    pub fn record_link(&mut self, statistics: &link::LinkStatistics) {
        let record = LinkStatisticsRecord::from_statistics(statistics);
        self.recorder.try_record(&self.topics.link, &record);
    }

    /// Record the pad's part of the step at `now`.
    pub fn record_pad(&mut self, now: std::time::Duration, step: &super::live_pad::PadStep) {
        let nanoseconds = |time: std::time::Duration| u64::try_from(time.as_nanos()).unwrap_or(u64::MAX);
        let sample = &step.sample;
        let record = PadSampleRecord {
            time_ns: nanoseconds(now),
            sample_time_ns: nanoseconds(sample.time),
            connected: sample.connected,
            calibrated: sample.calibrated,
            deadman_held: sample.deadman_held,
            emergency_stop: sample.emergency_stop,
            raw: StickValues::of(&sample.raw),
            calibrated_tilt: StickValues::of(&sample.handles),
            correction: step.demonstration,
        };
        self.recorder.try_record(&self.topics.pad, &record);
    }

    /// Record an event the operator was shown, on `/events` (`foxglove.Log`), so Foxglove's Log panel and
    /// `logs info` list what the operator saw.
    pub fn record_event(&mut self, severity: crate::ui::events::Severity, text: &str) {
        let level = match severity {
            crate::ui::events::Severity::Info => logs::LogLevel::Info,
            crate::ui::events::Severity::Warning => logs::LogLevel::Warning,
            crate::ui::events::Severity::Critical => logs::LogLevel::Error,
        };
        self.recorder.try_log(level, "station", text);
    }

    /// Record an event the agent reported (fall, watchdog, clamps, LoLA faults, gait switches).
    pub fn record_agent_event(&mut self, event: &protocol::AgentEvent) {
        self.recorder.try_record(&self.topics.agent_events, event);
    }

    /// Record the loopback simulator's ground truth beside the frame the step saw. The truth is the
    /// simulator's newest, which can be one 12 ms cycle ahead of that frame.
    pub fn record_truth(&mut self, truth: &sim::GroundTruth, sequence: u64) {
        let record = crate::lockstep::truth_record(truth, sequence);
        self.recorder.try_record(&self.topics.ground_truth, &record);
    }

    /// Record an ack or nack.
    pub fn record_reply(&mut self, reply: &Reply) {
        self.recorder.try_record(&self.topics.replies, reply);
    }

    /// Finish the file; returns its path, or `None` when finishing failed (the alert says why).
    pub fn finish(self) -> Option<PathBuf> {
        let path = self.recorder.path().to_owned();
        let finished = self.recorder.finish();
        super::signals::set_current_recording(None);
        finished.ok().map(|_| path)
    }
}
