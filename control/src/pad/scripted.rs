//! The scripted demonstrator as a pad: it watches the robot and tilts virtual handles.

use std::time::Duration;

use crate::demonstrator::{Demonstrator, DemonstratorConfig, DemonstratorError, HandleTilts};
use protocol::Imu;

use super::sample::PadSample;
use super::source::PadSource;

/// A [`PadSource`] driven by `control::demonstrator`: always connected and calibrated, deadman held, never
/// an emergency stop. Its handle tilts then take exactly the path a real pad's do.
#[derive(Debug, Clone)]
pub struct ScriptedPad {
    demonstrator: Demonstrator,
    handles: HandleTilts,
}

impl ScriptedPad {
    /// A scripted pad with these demonstrator parameters.
    pub fn new(config: DemonstratorConfig) -> Result<Self, DemonstratorError> {
        Ok(ScriptedPad {
            demonstrator: Demonstrator::new(config)?,
            handles: HandleTilts::default(),
        })
    }
}

impl PadSource for ScriptedPad {
    fn sample(&mut self, now: Duration, imu: Option<&Imu>) -> PadSample {
        if let Some(imu) = imu {
            self.handles = self.demonstrator.observe(now, imu);
        }
        PadSample {
            time: now,
            handles: self.handles,
            raw: self.handles,
            deadman_held: true,
            drive_held: false,
            emergency_stop: false,
            connected: true,
            calibrated: true,
        }
    }

    fn describe(&self) -> String {
        let config = self.demonstrator.config();
        format!(
            "scripted demonstrator (delay {} ms, roll gain {}, pitch gain {}, seed {})",
            config.reaction_delay.as_millis(),
            config.roll_gain,
            config.pitch_gain,
            config.seed
        )
    }
}
