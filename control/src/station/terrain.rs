//! Terrain recognition inside the station step: the TDSM recogniser sees every frame, and when its
//! decision changes the station asks for the matching gait. Running it inside the core is what makes the
//! live, lockstep and replayed decisions the same.

use protocol::{GaitTag, SensorFrame};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::imu_calibration::ImuCalibration;
use crate::tdsm::{TdsmModel, Terrain};
use crate::terrain::{DeciderConfig, RecognitionEvent, TerrainRecognizer};

/// The model and decision tuning a station recognises terrain with. Recorded with the station's
/// configuration at the start of every log (the model is large, so its JSON schema is left open).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TerrainSetup {
    /// The per-phase classifiers.
    #[schemars(schema_with = "open_schema")]
    pub model: TdsmModel,
    /// Voting, hysteresis and dwell.
    #[schemars(schema_with = "open_schema")]
    pub decider: DeciderConfig,
}

fn open_schema(_generator: &mut schemars::SchemaGenerator) -> schemars::Schema {
    schemars::json_schema!({ "type": "object" })
}

/// One phase's recognition, for the log and the UI.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct TerrainEstimate {
    /// Walk period.
    pub cycle: u64,
    /// Phase index.
    pub phase: u16,
    /// The phase's most probable terrain.
    pub terrain: Terrain,
    /// Its probability.
    pub confidence: f64,
    /// The decision after this phase.
    pub decision: Terrain,
    /// Whether the decision changed with this phase.
    pub switched: bool,
}

/// The gait database entry for a terrain.
pub fn gait_for(terrain: Terrain) -> GaitTag {
    match terrain {
        Terrain::Uphill => GaitTag::Uphill,
        Terrain::Flat => GaitTag::Flat,
        Terrain::Downhill => GaitTag::Downhill,
    }
}

/// The recogniser as the station runs it.
#[derive(Debug, Clone)]
pub struct Recognition {
    recognizer: Option<TerrainRecognizer>,
    problem: Option<String>,
    imu: Option<ImuCalibration>,
}

impl Recognition {
    /// Recognition with `setup`, or none. A model that cannot be used disables recognition with the
    /// reason kept for the operator; the robot keeps its gait.
    /// `imu` is the robot's calibration, taken out of every frame before the recogniser sees it.
    pub fn new(setup: Option<&TerrainSetup>, imu: Option<ImuCalibration>) -> Self {
        let (recognizer, problem) =
            match setup.map(|setup| TerrainRecognizer::new(setup.model.clone(), setup.decider)) {
                None => (None, None),
                Some(Ok(recognizer)) => (Some(recognizer), None),
                Some(Err(error)) => (None, Some(error.to_string())),
            };
        Recognition {
            recognizer,
            problem,
            imu,
        }
    }

    /// Record why there is no recognition at all (no model for the gait's timing), for the operator.
    pub fn set_unavailable(&mut self, reason: Option<String>) {
        if self.recognizer.is_none() {
            self.problem = reason;
        }
    }

    /// Why recognition is off, if it was meant to be on.
    pub fn problem(&self) -> Option<&str> {
        self.problem.as_deref()
    }

    /// Feed a frame; returns the phase's estimate when a phase was classified.
    pub fn observe(&mut self, frame: &SensorFrame) -> Option<TerrainEstimate> {
        let recognizer = self.recognizer.as_mut()?;
        let event = match &self.imu {
            Some(calibration) => recognizer.observe(&calibration.correct_frame(frame)),
            None => recognizer.observe(frame),
        };
        match event? {
            RecognitionEvent::Classified {
                result,
                decision,
                switched,
            } => Some(TerrainEstimate {
                cycle: result.cycle,
                phase: result.phase,
                terrain: result.terrain,
                confidence: result.confidence,
                decision,
                switched,
            }),
            RecognitionEvent::Skipped { .. } => None,
            RecognitionEvent::Disabled(error) => {
                self.problem = Some(error.to_string());
                None
            }
        }
    }
}
