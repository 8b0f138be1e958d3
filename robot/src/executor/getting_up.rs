//! The executor's rules for getting up ([`super::getup`] holds the motion): when a `GetUp` is accepted,
//! how the motion runs each cycle, and how anything that interrupts it (a failed checkpoint, the
//! emergency stop, `Disarm`, the watchdog, a critical joint, a stop signal) leaves the robot: a soft hold
//! at the fall protection's impact stiffness for its settle time, then relaxed and lying, as after a fall.
//! A half-risen robot cannot stand, so nothing ends a get-up in a stand but its own last checkpoint.
//! docs/agent.md, "Getting up", states the rules for the operator.

use std::time::Duration;

use protocol::{AgentEvent, ArmState, BodySensors, GetUpEvent, NackReason, ProgramKind};

use super::Executor;
use super::fall::FallPhase;
use super::getup::{self, GetUp, GetUpStep};

/// Why walks, stands and sits are refused while the robot lies after a fall or gets up.
pub const LYING_PROGRAM_REFUSAL: &str =
    "the robot is lying after a fall: get it up first (GetUp), or Disarm to keep it down";

impl Executor {
    /// Whether the robot lies after a fall (the IMU still far from upright) or is getting up: then only
    /// `GetUp`, `Disarm`, `EmergencyStop` and `Relax` change what it does.
    pub(super) fn lying_after_fall(&self) -> bool {
        self.program == ProgramKind::GetUp || (self.fall_detected && self.fall.tilted(&self.config.fall))
    }

    /// Whether a get-up is running.
    pub fn getting_up(&self) -> Option<&GetUp> {
        self.getup.as_ref()
    }

    /// The `GetUp` command at `now`: refused unless armed, lying on the front or back, and still.
    pub(super) fn start_getup(&mut self, now: Duration) -> Result<(), NackReason> {
        if self.arm == ArmState::EmergencyStopped {
            return Err(NackReason::EmergencyStopLatched);
        }
        if self.arm != ArmState::Armed || self.watchdog.in_fallback() {
            return Err(NackReason::NotArmed);
        }
        if self.program == ProgramKind::GetUp {
            return Err(NackReason::Invalid(
                "GetUp refused: already getting up".to_owned(),
            ));
        }
        let config = self.config.getup;
        let Some(side) = getup::lying_side(&self.last_imu, &config) else {
            return Err(NackReason::Invalid(format!(
                "GetUp refused: the robot does not lie on its front or back (torso pitch {:.0}°, roll {:.0}°); \
                 roll it onto its front or back first",
                self.last_imu.angles.pitch.to_degrees(),
                self.last_imu.angles.roll.to_degrees()
            )));
        };
        let still_for = self.still.still_for(now);
        if still_for < config.still_time {
            return Err(NackReason::Invalid(format!(
                "GetUp refused: the robot is not lying still (turning at {:.2} rad/s, still for {} ms of the {} ms needed)",
                self.still.rate(),
                still_for.as_millis(),
                config.still_time.as_millis()
            )));
        }
        if let Some(reason) = self.health.refuse_walk() {
            return Err(reason);
        }
        self.transition = None;
        self.relax_when_seated = false;
        self.program = ProgramKind::GetUp;
        self.getup = Some(GetUp::start(side, config.motion(side), now, self.last_measured));
        self.pending_events
            .push(AgentEvent::GetUp(GetUpEvent::Started(side)));
        Ok(())
    }

    /// One cycle of a running get-up: advance the motion, check the torso, finish or abort.
    pub(super) fn run_getup(&mut self, now: Duration, sensors: &BodySensors, events: &mut Vec<AgentEvent>) {
        self.still.update(now, &sensors.imu, &self.config.getup);
        let Some(motion) = &mut self.getup else {
            return;
        };
        match motion.step(now, &sensors.imu, &self.config.getup) {
            GetUpStep::Running => {}
            GetUpStep::Failed(failure) => {
                self.abort_getup(now);
                events.push(AgentEvent::GetUp(GetUpEvent::Aborted(failure.to_string())));
            }
            GetUpStep::Done => {
                // Upright: the fall is over. The robot stands disarmed, to be armed again to walk.
                self.getup = None;
                self.fall_detected = false;
                self.fall.phase = FallPhase::Upright;
                if self.arm == ArmState::Armed {
                    self.arm = ArmState::Disarmed;
                }
                self.begin_pose(now, ProgramKind::Stand);
                events.push(AgentEvent::GetUp(GetUpEvent::Finished));
            }
        }
    }

    /// Stop a running get-up at `now` (nothing if none runs): hold the current targets softly for the
    /// fall protection's settle time, then relax, lying. Returns whether one was running.
    pub(super) fn abort_getup(&mut self, now: Duration) -> bool {
        let Some(motion) = self.getup.take() else {
            return false;
        };
        self.interrupted_getup(now, motion);
        true
    }

    /// Stop a running get-up for `why` (emergency stop, Disarm, watchdog, heat, stop signal) and tell
    /// the operator.
    pub(super) fn interrupt_getup(&mut self, now: Duration, why: &str) -> bool {
        let running = self.abort_getup(now);
        if running {
            self.push_event(AgentEvent::GetUp(GetUpEvent::Aborted(why.to_owned())));
        }
        running
    }

    fn interrupted_getup(&mut self, now: Duration, motion: GetUp) {
        let direction = match motion.side() {
            getup::LyingSide::Front => protocol::FallDirection::Front,
            getup::LyingSide::Back => protocol::FallDirection::Back,
        };
        self.fall_detected = true;
        self.fall.hold_softly(motion.actuation().position, direction, now);
        self.program = ProgramKind::Relaxed;
        self.transition = None;
    }
}
