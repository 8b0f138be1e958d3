//! Online terrain recognition: sensor frames in, one classification per phase and a stable decision out.
//!
//! It chains the delay line, the model and the decider. A model that does not fit the stream (another
//! gait period) disables recognition with a clear error instead of guessing: the decision then stays where
//! it was, so the robot keeps its gait. A window with a NaN skips its phase and is counted. After
//! construction nothing here allocates.

use protocol::SensorFrame;

use super::decider::{DeciderConfig, DeciderConfigError, TerrainDecider};
use crate::tdsm::{DelayLine, ModelInvalid, SkipReason, TdsmModel, Terrain, WindowContent};

/// Why recognition is off.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecognitionError {
    /// The model is malformed.
    #[error("terrain recognition disabled: {0}")]
    InvalidModel(#[from] ModelInvalid),
    /// The decider settings are malformed.
    #[error("terrain recognition disabled: {0}")]
    InvalidDecider(#[from] DeciderConfigError),
    /// The sensor stream walks at another gait period than the model was trained at.
    #[error(
        "terrain recognition disabled: the robot walks a {:.3} s gait period, the model was trained at {:.3} s; the current gait is kept",
        *stream_ns as f64 * 1e-9,
        *model_ns as f64 * 1e-9
    )]
    PeriodMismatch {
        /// The measured period of the stream, ns.
        stream_ns: u64,
        /// The model's gait period, ns.
        model_ns: u64,
    },
}

/// One slot's classification, for the UI's per-slot strip.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseResult {
    /// Walk period.
    pub cycle: u64,
    /// The model's slot index (the paper's phase: 0..slot_count).
    pub phase: u16,
    /// Most probable terrain.
    pub terrain: Terrain,
    /// Its probability.
    pub confidence: f64,
}

/// What one frame caused.
#[derive(Debug, Clone, PartialEq)]
pub enum RecognitionEvent {
    /// A phase ended and was classified.
    Classified {
        /// The phase's result.
        result: PhaseResult,
        /// The decision after it.
        decision: Terrain,
        /// Whether the decision changed with this phase: time to ask for the matching gait.
        switched: bool,
    },
    /// A phase ended without a usable window.
    Skipped {
        /// Walk period.
        cycle: u64,
        /// Phase index.
        phase: u16,
        /// Why.
        reason: SkipReason,
    },
    /// Recognition has just been disabled; it stays off.
    Disabled(RecognitionError),
}

/// Counters for telemetry.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RecognitionCounts {
    /// Phases classified.
    pub classified: u64,
    /// Phases skipped for a NaN or infinite value.
    pub skipped_not_finite: u64,
    /// Phases skipped because the window was incomplete (start of a walk, joining mid-phase).
    pub skipped_incomplete: u64,
    /// Decision changes.
    pub switches: u64,
    /// Phases classified but kept out of the decision because a push shook them (or one just before).
    pub disturbed: u64,
}

/// Frames in, decisions out.
#[derive(Debug, Clone)]
pub struct TerrainRecognizer {
    model: TdsmModel,
    delay_line: DelayLine,
    decider: TerrainDecider,
    disabled: Option<RecognitionError>,
    strip: Vec<Option<PhaseResult>>,
    counts: RecognitionCounts,
}

impl TerrainRecognizer {
    /// A recognizer for a validated model.
    pub fn new(model: TdsmModel, config: DeciderConfig) -> Result<TerrainRecognizer, RecognitionError> {
        model.validate()?;
        let delay_line = DelayLine::new(&model.spec).map_err(|error| ModelInvalid {
            field: "spec".into(),
            problem: error.to_string(),
        })?;
        let decider = TerrainDecider::new(config.in_slots(model.spec.slot_duration()))?;
        Ok(TerrainRecognizer {
            strip: vec![None; usize::from(model.spec.slot_count)],
            model,
            delay_line,
            decider,
            disabled: None,
            counts: RecognitionCounts::default(),
        })
    }

    /// The model in use.
    pub fn model(&self) -> &TdsmModel {
        &self.model
    }

    /// The current decision (unchanged while disabled).
    pub fn decision(&self) -> Terrain {
        self.decider.decision()
    }

    /// Why recognition is off, if it is.
    pub fn disabled(&self) -> Option<&RecognitionError> {
        self.disabled.as_ref()
    }

    /// The latest result for each phase of the period, for the UI.
    pub fn strip(&self) -> &[Option<PhaseResult>] {
        &self.strip
    }

    /// Evidence behind a possible switch, 0..1 of the way to the threshold, per terrain.
    pub fn decider(&self) -> &TerrainDecider {
        &self.decider
    }

    /// Counters.
    pub fn counts(&self) -> RecognitionCounts {
        RecognitionCounts {
            switches: self.decider.switches(),
            disturbed: self.decider.disturbed(),
            ..self.counts
        }
    }

    /// Feed one frame.
    pub fn observe(&mut self, frame: &SensorFrame) -> Option<RecognitionEvent> {
        if self.disabled.is_some() {
            return None;
        }
        let window = self.delay_line.push(frame)?;
        let (cycle, phase, peak_angular_rate) = (window.cycle, window.slot, window.peak_angular_rate);
        let features = match window.content {
            WindowContent::Features(features) => features,
            WindowContent::Skipped(SkipReason::PeriodMismatch { stream_ns, model_ns }) => {
                let error = RecognitionError::PeriodMismatch { stream_ns, model_ns };
                self.disabled = Some(error.clone());
                return Some(RecognitionEvent::Disabled(error));
            }
            WindowContent::Skipped(reason) => {
                match reason {
                    SkipReason::NotFinite => {
                        self.counts.skipped_not_finite += 1;
                        self.decider.skip();
                    }
                    _ => self.counts.skipped_incomplete += 1,
                }
                return Some(RecognitionEvent::Skipped { cycle, phase, reason });
            }
        };
        let Ok(classification) = self.model.classify(phase, features) else {
            // The delay line checked width and finiteness and the model its phases: count it as a skip.
            self.counts.skipped_not_finite += 1;
            self.decider.skip();
            return Some(RecognitionEvent::Skipped {
                cycle,
                phase,
                reason: SkipReason::NotFinite,
            });
        };
        let result = PhaseResult {
            cycle,
            phase,
            terrain: classification.terrain(),
            confidence: classification.confidence(),
        };
        if let Some(slot) = self.strip.get_mut(usize::from(phase)) {
            *slot = Some(result);
        }
        self.counts.classified += 1;
        let switched = self
            .decider
            .observe_gated(&classification, peak_angular_rate)
            .is_some();
        Some(RecognitionEvent::Classified {
            result,
            decision: self.decider.decision(),
            switched,
        })
    }
}
