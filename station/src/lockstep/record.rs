//! Recording a lockstep session: every cycle's frame, truth, step inputs and outputs, replies and agent
//! events, stamped with a virtual clock from a fixed epoch so two runs with one seed write identical times.

use std::path::Path;

use logs::recorder::{MessageTime, Recorded, RecorderOptions};
use logs::{FIXED_EPOCH_UNIX_NS, LogsError, Recorder, SessionInfo, VirtualClock};
use protocol::HipCorrection;
use sim::{GroundTruth, SegmentKind};

use control::station::OperatorEvent;

use super::CycleReport;
use crate::topics::{GroundTruthRecord, PushRecord, StepInputRecord, StepOutputRecord, TerrainLabel, Topics};

/// The terrain label of a course segment kind.
pub fn terrain_label(kind: SegmentKind) -> TerrainLabel {
    match kind {
        SegmentKind::Flat => TerrainLabel::Flat,
        SegmentKind::Uphill => TerrainLabel::Uphill,
        SegmentKind::Downhill => TerrainLabel::Downhill,
    }
}

/// The log record of the simulator's truth for the frame `sequence`.
pub fn truth_record(truth: &GroundTruth, sequence: u64) -> GroundTruthRecord {
    GroundTruthRecord {
        time_s: truth.time.as_secs_f64(),
        distance_m: truth.distance,
        segment: truth.segment,
        terrain: terrain_label(truth.segment_kind),
        slope_deg: truth.slope.to_degrees(),
        torso_roll: truth.torso.roll,
        torso_pitch: truth.torso.pitch,
        fallen: truth.fallen,
        sequence,
        pushes: truth.pushes,
        last_push: truth.last_push.as_ref().map(PushRecord::of),
    }
}

/// Records a lockstep session. Lockstep waits for queue space rather than dropping, because a log that
/// differs from the run could not be replayed.
pub struct LockstepRecorder {
    recorder: Recorder,
    clock: VirtualClock,
    topics: Topics,
    rejected: u64,
}

impl LockstepRecorder {
    /// Create the file at `path` (which must not exist) and record the station's configuration first, so
    /// replay can rebuild the same core.
    pub fn create(
        path: &Path,
        session: &SessionInfo,
        config: &control::station::StationConfig,
    ) -> Result<LockstepRecorder, LogsError> {
        let clock = VirtualClock::starting_at(FIXED_EPOCH_UNIX_NS);
        let recorder = Recorder::create(path, session, RecorderOptions::default(), clock.clone())?;
        let topics = Topics::default();
        let outcome = recorder.record_waiting(&topics.config, config, MessageTime::at(FIXED_EPOCH_UNIX_NS));
        if let Some(file) = crate::topics::config_as_loaded_file(config) {
            recorder.record_loaded_file(&file)?;
        }
        crate::runtime::signals::set_current_recording(Some(recorder.finish_handle()));
        let mut this = LockstepRecorder {
            recorder,
            clock,
            topics,
            rejected: 0,
        };
        this.count(outcome);
        Ok(this)
    }

    /// Messages that could not be recorded (serialisation failures or a stopped recorder).
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// Record one cycle.
    pub fn record(
        &mut self,
        report: &CycleReport<'_>,
        events: &[OperatorEvent],
        demonstration: Option<HipCorrection>,
    ) {
        let step_time = report.frame.robot_time_ns;
        self.clock.set_elapsed(std::time::Duration::from_nanos(step_time));
        let now = FIXED_EPOCH_UNIX_NS.saturating_add(step_time);
        let sequence = report.frame.sequence;
        let stamped = MessageTime {
            log_time_unix_ns: now,
            publish_time_unix_ns: now,
            sequence: (sequence & u64::from(u32::MAX)) as u32,
        };
        let plain = MessageTime::at(now);
        let topics = self.topics.clone();
        let mut outcomes = [Recorded::Queued; 4];
        outcomes[0] = self
            .recorder
            .record_waiting(&topics.sensors, report.frame, stamped);
        outcomes[1] = self.recorder.record_waiting(
            &topics.ground_truth,
            &truth_record(&report.truth, sequence),
            stamped,
        );
        let input = StepInputRecord {
            time_ns: step_time,
            sensor_sequence: Some(sequence),
            demonstration,
            events: events.to_vec(),
        };
        outcomes[2] = self.recorder.record_waiting(&topics.inputs, &input, plain);
        let output_record = StepOutputRecord::from_output(step_time, report.output);
        outcomes[3] = self
            .recorder
            .record_waiting(&topics.outputs, &output_record, plain);
        for (_, reply) in report.outcomes {
            if let Ok(reply) = reply {
                self.count(self.recorder.record_waiting(&topics.replies, reply, plain));
            }
        }
        for event in report.agent_events {
            self.count(self.recorder.record_waiting(&topics.agent_events, event, plain));
        }
        for outcome in outcomes {
            self.count(outcome);
        }
    }

    fn count(&mut self, outcome: Recorded) {
        if outcome != Recorded::Queued {
            self.rejected += 1;
        }
    }

    /// Write the summary and close the file.
    pub fn finish(self) -> Result<std::path::PathBuf, LogsError> {
        let path = self.recorder.path().to_owned();
        let finished = self.recorder.finish();
        crate::runtime::signals::set_current_recording(None);
        finished?;
        Ok(path)
    }
}
