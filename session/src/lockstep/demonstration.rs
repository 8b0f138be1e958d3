//! The scripted demonstrator as a lockstep corrector: it takes the same path as a real pad — a
//! `PadSource` sample through the `PadCorrector` (γ scaling, deadman, bound) — and the result is the
//! demonstration correction the station sends with a 100 ms expiry.

use std::time::Duration;

use control::demonstrator::{DemonstratorConfig, DemonstratorError};
use protocol::{HipCorrection, SensorFrame};

use super::walk::Corrector;
use control::pad::{PadCorrector, PadMapping, PadOutput, PadSource, ScriptedPad};

/// The scripted demonstrator behind the real pad path.
pub struct ScriptedDemonstration {
    pad: ScriptedPad,
    corrector: PadCorrector,
}

impl ScriptedDemonstration {
    /// A demonstrator with `config` and the default (paper) pad mapping.
    pub fn new(config: DemonstratorConfig) -> Result<Self, DemonstratorError> {
        Ok(ScriptedDemonstration {
            pad: ScriptedPad::new(config)?,
            corrector: PadCorrector::new(PadMapping::default()),
        })
    }
}

impl Corrector for ScriptedDemonstration {
    fn correction(&mut self, frame: &SensorFrame) -> Option<HipCorrection> {
        let now = Duration::from_nanos(frame.robot_time_ns);
        let sample = self.pad.sample(now, Some(&frame.imu));
        match self.corrector.step(now, &sample) {
            PadOutput::Correction(correction) => Some(correction),
            PadOutput::Silent | PadOutput::EmergencyStop => None,
        }
    }
}
