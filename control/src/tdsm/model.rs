//! A trained TDSM model: the feature spec, and for every phase its normalisation and network.
//!
//! Classification normalises into a stack buffer and runs the phase's network, so it allocates nothing;
//! the model is immutable once built, which lets the station share it with the UI and the evaluator.

use serde::{Deserialize, Serialize};

use super::dataset::Normalisation;
use super::features::{FeatureSpec, MAX_INPUTS};
use super::network::{Classification, Mlp};

/// One phase's normalisation and network.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseClassifier {
    /// Applied to the raw window before the network.
    pub normalisation: Normalisation,
    /// The classifier.
    pub network: Mlp,
}

/// Why a model is malformed: the dotted field and the problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("TDSM model field `{field}` {problem}")]
pub struct ModelInvalid {
    /// Dotted path of the field.
    pub field: String,
    /// What is wrong.
    pub problem: String,
}

/// Why one window could not be classified.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum ClassifyError {
    /// The phase index is past the model's phases.
    #[error("slot {phase} is out of range: the model has {phase_count} slots")]
    PhaseOutOfRange {
        /// The phase asked for.
        phase: u16,
        /// Phases in the model.
        phase_count: usize,
    },
    /// The window is not K·N wide.
    #[error("window has {found} values, the model's feature spec needs {expected}")]
    WindowWidth {
        /// Values given.
        found: usize,
        /// K·N.
        expected: usize,
    },
    /// A value is NaN or infinite.
    #[error("window value {index} is {value}")]
    NotFinite {
        /// Position in the window.
        index: usize,
        /// The value.
        value: f64,
    },
}

/// The 32 (by default) per-phase classifiers and the spec they read.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TdsmModel {
    /// What the networks read.
    pub spec: FeatureSpec,
    /// One classifier per phase, in phase order.
    pub phases: Vec<PhaseClassifier>,
}

impl TdsmModel {
    /// Check that the spec is valid and every phase's normalisation and network match it.
    pub fn validate(&self) -> Result<(), ModelInvalid> {
        let invalid = |field: String, problem: String| ModelInvalid { field, problem };
        self.spec
            .validate()
            .map_err(|error| invalid("spec".into(), error.to_string()))?;
        if self.phases.len() != usize::from(self.spec.slot_count) {
            return Err(invalid(
                "phases".into(),
                format!(
                    "has {} entries, spec.slot_count is {}",
                    self.phases.len(),
                    self.spec.slot_count
                ),
            ));
        }
        let inputs = self.spec.input_count();
        for (index, phase) in self.phases.iter().enumerate() {
            let field = |part: &str| format!("phases[{index}].{part}");
            phase
                .network
                .validate()
                .map_err(|problem| invalid(field("network"), problem))?;
            if phase.network.input_count() != inputs {
                return Err(invalid(
                    field("network"),
                    format!(
                        "has {} inputs, the spec gives {inputs}",
                        phase.network.input_count()
                    ),
                ));
            }
            let normalisation = &phase.normalisation;
            if normalisation.mean.len() != inputs || normalisation.scale.len() != inputs {
                return Err(invalid(
                    field("normalisation"),
                    format!(
                        "has {} means and {} scales, expected {inputs} each",
                        normalisation.mean.len(),
                        normalisation.scale.len()
                    ),
                ));
            }
            if let Some(bad) = normalisation.mean.iter().find(|value| !value.is_finite()) {
                return Err(invalid(field("normalisation.mean"), format!("holds {bad}")));
            }
            if let Some(bad) = normalisation
                .scale
                .iter()
                .find(|value| !(value.is_finite() && **value > 0.0))
            {
                return Err(invalid(
                    field("normalisation.scale"),
                    format!("holds {bad}, expected a positive finite value"),
                ));
            }
        }
        Ok(())
    }

    /// Classify one phase's raw window (as produced by the delay line). Allocates nothing.
    pub fn classify(&self, phase: u16, window: &[f64]) -> Result<Classification, ClassifyError> {
        let classifier = self
            .phases
            .get(usize::from(phase))
            .ok_or(ClassifyError::PhaseOutOfRange {
                phase,
                phase_count: self.phases.len(),
            })?;
        let expected = classifier.network.input_count();
        if window.len() != expected || expected > MAX_INPUTS {
            return Err(ClassifyError::WindowWidth {
                found: window.len(),
                expected,
            });
        }
        if let Some((index, value)) = window.iter().enumerate().find(|(_, value)| !value.is_finite()) {
            return Err(ClassifyError::NotFinite { index, value: *value });
        }
        let mut normalised = [0.0; MAX_INPUTS];
        classifier
            .normalisation
            .apply(window, &mut normalised[..expected]);
        Ok(classifier.network.classify(&normalised[..expected]))
    }
}
