//! From a pad sample to what the station sends: nothing, an emergency stop, or a hip correction.

use std::time::Duration;

use crate::policy::{CorrectionClamp, PAPER_GAMMA};
use protocol::HipCorrection;
use serde::{Deserialize, Serialize};

use super::sample::PadSample;

/// How handle tilts become corrections.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PadMapping {
    /// γ: rad of hip correction per unit of handle tilt (the paper's 0.1). A handle tilted forward or to
    /// the right gives a negative hip pitch or roll, which bends that half forward or to the right.
    pub gamma: f32,
    /// A sample older than this is stale and gives zero correction.
    pub maximum_age: Duration,
    /// After the deadman is pressed the correction fades in over this long, so it never jumps.
    pub engage_ramp: Duration,
    /// Corrections beyond ± this (rad) are clamped and counted.
    pub bound: f32,
}

impl Default for PadMapping {
    fn default() -> Self {
        PadMapping {
            gamma: PAPER_GAMMA,
            maximum_age: Duration::from_millis(100),
            engage_ramp: Duration::from_millis(200),
            bound: PAPER_GAMMA,
        }
    }
}

/// What to send for one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PadOutput {
    /// Send nothing from this pad: it is connected but not calibrated.
    Silent,
    /// The emergency stop is latched: stop the robot.
    EmergencyStop,
    /// Send this correction (zero when the deadman is released, the pad is gone or the sample is stale).
    Correction(HipCorrection),
}

/// Applies the mapping, the deadman, the emergency-stop latch and the clamp. Pure: time is an argument.
#[derive(Debug, Clone, PartialEq)]
pub struct PadCorrector {
    mapping: PadMapping,
    clamp: CorrectionClamp,
    engaged_since: Option<Duration>,
    emergency_stop: bool,
}

impl PadCorrector {
    /// A corrector with this mapping.
    pub fn new(mapping: PadMapping) -> Self {
        PadCorrector {
            mapping,
            clamp: CorrectionClamp::new(mapping.bound),
            engaged_since: None,
            emergency_stop: false,
        }
    }

    /// The mapping.
    pub fn mapping(&self) -> &PadMapping {
        &self.mapping
    }

    /// How many joint values have been clamped, and how many were not finite.
    pub fn clamp_counts(&self) -> (u64, u64) {
        (self.clamp.clamped(), self.clamp.rejected())
    }

    /// Clear the latched emergency stop (the operator re-arms). The source's latch must be cleared too.
    pub fn reset_emergency_stop(&mut self) {
        self.emergency_stop = false;
    }

    /// What to send at station time `now` for `sample`.
    pub fn step(&mut self, now: Duration, sample: &PadSample) -> PadOutput {
        if sample.emergency_stop {
            self.emergency_stop = true;
        }
        if self.emergency_stop {
            self.engaged_since = None;
            return PadOutput::EmergencyStop;
        }
        if !sample.connected {
            self.engaged_since = None;
            return PadOutput::Correction(HipCorrection::default());
        }
        if !sample.calibrated {
            self.engaged_since = None;
            return PadOutput::Silent;
        }
        let stale = now.saturating_sub(sample.time) > self.mapping.maximum_age;
        if stale || !sample.deadman_held {
            self.engaged_since = None;
            return PadOutput::Correction(HipCorrection::default());
        }
        let since = *self.engaged_since.get_or_insert(now);
        let ramp = self.mapping.engage_ramp.as_secs_f32();
        let fade = if ramp > 0.0 {
            (now.saturating_sub(since).as_secs_f32() / ramp).min(1.0)
        } else {
            1.0
        };
        // Hip strategy: a positive hip joint angle turns the torso back (pitch) or left (roll) relative to
        // the leg, so bending a half forward or to the right, as the handle shows, needs the negated value.
        let scale = -self.mapping.gamma * fade;
        let handles = &sample.handles;
        PadOutput::Correction(self.clamp.apply(HipCorrection {
            left_roll: scale * handles.left.roll,
            left_pitch: scale * handles.left.pitch,
            right_roll: scale * handles.right.roll,
            right_pitch: scale * handles.right.pitch,
        }))
    }
}
