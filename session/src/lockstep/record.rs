//! Recording a lockstep session: the one session recorder on a virtual clock (it waits for queue space
//! and stamps from a fixed epoch, so two runs with one seed write identical files).

use control::station::OperatorEvent;
use protocol::HipCorrection;

use super::CycleReport;
pub use crate::record::truth_record;
use crate::record::{RecordedCycle, SessionRecorder};

/// The recorder of lockstep sessions: [`SessionRecorder::create`] makes one on a virtual clock.
pub type LockstepRecorder = SessionRecorder;

impl SessionRecorder {
    /// Record one lockstep cycle.
    pub fn record(
        &mut self,
        report: &CycleReport<'_>,
        events: &[OperatorEvent],
        demonstration: Option<HipCorrection>,
    ) {
        let cycle = RecordedCycle {
            time: std::time::Duration::from_nanos(report.frame.robot_time_ns),
            frame: Some(report.frame),
            events,
            demonstration,
            output: report.output,
            truth: Some(&report.truth),
            outcomes: report.outcomes,
            agent_events: report.agent_events,
        };
        self.record_cycle(&cycle);
        // A lockstep session has no events panel whose lines could be recorded: tell them from the cycle.
        for event in self.lockstep_events.of(&cycle) {
            self.record_event_as(event.level, event.name, &event.text);
        }
    }
}
