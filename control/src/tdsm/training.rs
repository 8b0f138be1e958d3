//! Seeded training of the per-phase networks: Levenberg–Marquardt (the tight MSE the paper trained to) and
//! Adam, both on the paper's loss, the mean squared error between softmax outputs and one-hot targets.
//!
//! Each phase is an independent problem, so [`train_phase`] is public: the station runs phases on several
//! threads while the core itself stays single-threaded and deterministic.

use serde::{Deserialize, Serialize};

use super::dataset::{Dataset, LabelledWindow, Normalisation};
use super::features::FeatureSpecError;
use super::model::{PhaseClassifier, TdsmModel};
use super::network::{MAX_HIDDEN, Mlp};
use super::optimizers::{Problem, adam, levenberg_marquardt};
use super::random::SeededRandom;

/// The optimiser and its settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Optimizer {
    /// Full-batch Adam.
    Adam {
        /// Step size.
        learning_rate: f64,
    },
    /// Levenberg–Marquardt on the output residuals.
    LevenbergMarquardt {
        /// Starting damping μ; it shrinks tenfold after a successful step and grows tenfold after a failed one.
        initial_damping: f64,
    },
}

/// How to train.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainingConfig {
    /// Hidden units per network.
    pub hidden_count: usize,
    /// The optimiser.
    pub optimizer: Optimizer,
    /// Stop once the training MSE is at or below this (the paper used 1e-10).
    pub target_mse: f64,
    /// Stop after this many optimiser steps.
    pub max_iterations: u32,
    /// Seed of the weight initialisation; phase p uses a seed derived from it and p.
    pub seed: u64,
    /// L2 penalty on the weights, added to the squared residuals as `weight_decay · Σθ²`: with the few
    /// dozen windows a phase has, an unpenalised fit to 1e-10 memorises the noise.
    pub weight_decay: f64,
}

impl Default for TrainingConfig {
    fn default() -> Self {
        TrainingConfig {
            hidden_count: 10,
            optimizer: Optimizer::LevenbergMarquardt {
                initial_damping: 1e-2,
            },
            target_mse: 1e-10,
            max_iterations: 60,
            seed: 1,
            weight_decay: 1e-2,
        }
    }
}

/// How training went for one phase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseTrainingReport {
    /// The phase.
    pub phase: u16,
    /// Training windows.
    pub samples: usize,
    /// Optimiser steps taken.
    pub iterations: u32,
    /// Final training MSE.
    pub mse: f64,
    /// Whether the MSE reached the target.
    pub reached_target: bool,
}

/// How training went, per phase.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainingReport {
    /// The settings used.
    pub config: TrainingConfig,
    /// One entry per phase.
    pub phases: Vec<PhaseTrainingReport>,
}

impl TrainingReport {
    /// Largest final MSE over the phases.
    pub fn worst_mse(&self) -> f64 {
        self.phases.iter().map(|phase| phase.mse).fold(0.0, f64::max)
    }
}

/// Why training could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrainingError {
    /// The dataset's spec is invalid.
    #[error(transparent)]
    Spec(#[from] FeatureSpecError),
    /// A phase has no training windows.
    #[error("phase {phase} has no training windows")]
    EmptyPhase {
        /// The phase.
        phase: u16,
    },
    /// A setting is out of range.
    #[error("training setting `{field}` is {value}, expected {expected}")]
    Setting {
        /// The setting.
        field: &'static str,
        /// Its value.
        value: String,
        /// The valid range.
        expected: &'static str,
    },
}

impl TrainingConfig {
    /// Check the settings.
    pub fn validate(&self) -> Result<(), TrainingError> {
        let setting = |field, value: String, expected| {
            Err(TrainingError::Setting {
                field,
                value,
                expected,
            })
        };
        if self.hidden_count == 0 || self.hidden_count > MAX_HIDDEN {
            return setting("hidden_count", self.hidden_count.to_string(), "1..=64");
        }
        if !(self.target_mse.is_finite() && self.target_mse >= 0.0) {
            return setting("target_mse", self.target_mse.to_string(), "a finite value ≥ 0");
        }
        if !(self.weight_decay.is_finite() && self.weight_decay >= 0.0) {
            return setting(
                "weight_decay",
                self.weight_decay.to_string(),
                "a finite value ≥ 0",
            );
        }
        let (field, value) = match self.optimizer {
            Optimizer::Adam { learning_rate } => ("optimizer.learning_rate", learning_rate),
            Optimizer::LevenbergMarquardt { initial_damping } => {
                ("optimizer.initial_damping", initial_damping)
            }
        };
        if !(value.is_finite() && value > 0.0) {
            return setting(field, value.to_string(), "a finite value > 0");
        }
        Ok(())
    }
}

/// Train one network per phase of `dataset`.
pub fn train(
    dataset: &Dataset,
    config: &TrainingConfig,
) -> Result<(TdsmModel, TrainingReport), TrainingError> {
    dataset.spec.validate()?;
    config.validate()?;
    let mut phases = Vec::with_capacity(usize::from(dataset.spec.slot_count));
    let mut reports = Vec::with_capacity(phases.capacity());
    for phase in 0..dataset.spec.slot_count {
        let windows: Vec<&LabelledWindow> = dataset.windows.iter().filter(|w| w.slot == phase).collect();
        let (classifier, report) = train_phase(phase, dataset.spec.input_count(), &windows, config)?;
        phases.push(classifier);
        reports.push(report);
    }
    Ok((
        TdsmModel {
            spec: dataset.spec.clone(),
            phases,
        },
        TrainingReport {
            config: *config,
            phases: reports,
        },
    ))
}

/// Train the network of one phase from its windows (each `input_count` wide).
pub fn train_phase(
    phase: u16,
    input_count: usize,
    windows: &[&LabelledWindow],
    config: &TrainingConfig,
) -> Result<(PhaseClassifier, PhaseTrainingReport), TrainingError> {
    config.validate()?;
    if windows.is_empty() {
        return Err(TrainingError::EmptyPhase { phase });
    }
    let normalisation = Normalisation::fit(input_count, windows.iter().map(|w| w.features.as_slice()));
    let mut inputs = vec![0.0; windows.len() * input_count];
    for (row, window) in inputs.chunks_exact_mut(input_count).zip(windows) {
        normalisation.apply(&window.features, row);
    }
    let problem = Problem {
        input_count,
        inputs,
        labels: windows.iter().map(|w| w.terrain).collect(),
    };
    let seed = config.seed ^ (u64::from(phase) + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15);
    let mut network = Mlp::initialised(input_count, config.hidden_count, &mut SeededRandom::new(seed));
    let (iterations, mse) = match config.optimizer {
        Optimizer::Adam { learning_rate } => adam(&mut network, &problem, learning_rate, config),
        Optimizer::LevenbergMarquardt { initial_damping } => {
            levenberg_marquardt(&mut network, &problem, initial_damping, config)
        }
    };
    Ok((
        PhaseClassifier {
            normalisation,
            network,
        },
        PhaseTrainingReport {
            phase,
            samples: windows.len(),
            iterations,
            mse,
            reached_target: mse <= config.target_mse,
        },
    ))
}

#[cfg(test)]
mod tests {
    use protocol::GaitTag;

    use super::*;
    use crate::tdsm::Terrain;

    /// Three clusters along the first input, with a seeded jitter.
    fn windows() -> Vec<LabelledWindow> {
        let mut random = SeededRandom::new(9);
        let mut windows = Vec::new();
        for sample in 0..60 {
            let terrain = Terrain::ALL[sample % 3];
            let centre = match terrain {
                Terrain::Uphill => 1.0,
                Terrain::Flat => 0.0,
                Terrain::Downhill => -1.0,
            };
            windows.push(LabelledWindow {
                data_set: 0,
                period: 0,
                slot: 0,
                terrain,
                gait: GaitTag::Flat,
                features: vec![centre + 0.2 * random.normal(), random.normal()],
            });
        }
        windows
    }

    #[test]
    fn levenberg_marquardt_reaches_a_tight_mse_and_is_deterministic() {
        let windows = windows();
        let references: Vec<&LabelledWindow> = windows.iter().collect();
        let config = TrainingConfig {
            hidden_count: 6,
            target_mse: 1e-8,
            max_iterations: 200,
            weight_decay: 0.0,
            ..TrainingConfig::default()
        };
        let (first, report) = train_phase(0, 2, &references, &config).unwrap();
        assert!(report.reached_target, "{report:?}");
        let (second, _) = train_phase(0, 2, &references, &config).unwrap();
        assert_eq!(first, second);
    }

    #[test]
    fn adam_learns_the_clusters() {
        let windows = windows();
        let references: Vec<&LabelledWindow> = windows.iter().collect();
        let config = TrainingConfig {
            hidden_count: 6,
            optimizer: Optimizer::Adam { learning_rate: 0.02 },
            target_mse: 1e-3,
            max_iterations: 3000,
            seed: 5,
            weight_decay: 0.0,
        };
        let (classifier, report) = train_phase(0, 2, &references, &config).unwrap();
        assert!(report.mse < 0.02, "{report:?}");
        let mut normalised = [0.0; 2];
        classifier.normalisation.apply(&[1.0, 0.0], &mut normalised);
        assert_eq!(
            classifier.network.classify(&normalised).terrain(),
            Terrain::Uphill
        );
        classifier.normalisation.apply(&[-1.0, 0.0], &mut normalised);
        assert_eq!(
            classifier.network.classify(&normalised).terrain(),
            Terrain::Downhill
        );
    }

    #[test]
    fn bad_settings_and_empty_phases_are_refused() {
        let config = TrainingConfig {
            hidden_count: 0,
            ..TrainingConfig::default()
        };
        assert!(
            config
                .validate()
                .unwrap_err()
                .to_string()
                .contains("hidden_count")
        );
        let error = train_phase(3, 2, &[], &TrainingConfig::default()).unwrap_err();
        assert_eq!(error, TrainingError::EmptyPhase { phase: 3 });
    }
}
