//! The seam every pad goes through: a real pad, the scripted demonstrator and tests alike.

use std::time::Duration;

use protocol::Imu;

use super::sample::{PadProblems, PadSample};

/// Something that can say what the pad looks like now.
pub trait PadSource {
    /// The latest sample at station time `now`. `imu` is the newest (smoothed) robot reading, which only a
    /// scripted demonstrator looks at; a real pad ignores it.
    fn sample(&mut self, now: Duration, imu: Option<&Imu>) -> PadSample;

    /// Values refused so far, for the operator.
    fn problems(&self) -> PadProblems {
        PadProblems::default()
    }

    /// Clear a latched emergency stop (the operator re-arms).
    fn reset_emergency_stop(&mut self) {}

    /// A one-line description for the UI and logs.
    fn describe(&self) -> String;
}

/// No pad: always disconnected, so the station sends nothing from it and works on.
#[derive(Debug, Clone, Default)]
pub struct NoPad {
    /// Why there is no pad, shown to the operator.
    pub reason: String,
}

impl PadSource for NoPad {
    fn sample(&mut self, now: Duration, _imu: Option<&Imu>) -> PadSample {
        PadSample {
            time: now,
            ..PadSample::default()
        }
    }

    fn describe(&self) -> String {
        format!("no gamepad ({})", self.reason)
    }
}
