//! Seeded training of the per-phase networks: Levenberg–Marquardt (the tight MSE the paper trained to) and
//! Adam, both on the paper's loss, the mean squared error between softmax outputs and one-hot targets.
//!
//! Each phase is an independent problem, so [`train_phase`] is public: the station runs phases on several
//! threads while the core itself stays single-threaded and deterministic.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

use super::dataset::{Dataset, LabelledWindow, Normalisation};
use super::features::FeatureSpecError;
use super::model::{PhaseClassifier, TdsmModel};
use super::network::{MAX_HIDDEN, Mlp};
use super::random::SeededRandom;
use super::terrain_class::Terrain;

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
    let mut phases = Vec::with_capacity(usize::from(dataset.spec.phase_count));
    let mut reports = Vec::with_capacity(phases.capacity());
    for phase in 0..dataset.spec.phase_count {
        let windows: Vec<&LabelledWindow> = dataset.windows.iter().filter(|w| w.phase == phase).collect();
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

/// Normalised inputs, row by row, and their labels.
struct Problem {
    input_count: usize,
    inputs: Vec<f64>,
    labels: Vec<Terrain>,
}

impl Problem {
    fn rows(&self) -> impl Iterator<Item = (&[f64], Terrain)> {
        self.inputs
            .chunks_exact(self.input_count)
            .zip(self.labels.iter().copied())
    }

    fn residual_count(&self) -> usize {
        self.labels.len() * Terrain::COUNT
    }
}

fn target(label: Terrain, class: usize) -> f64 {
    if label.index() == class { 1.0 } else { 0.0 }
}

fn mean_squared_error(network: &Mlp, problem: &Problem) -> f64 {
    let mut total = 0.0;
    for (inputs, label) in problem.rows() {
        let trace = network.forward(inputs);
        for (class, probability) in trace.probabilities.iter().enumerate() {
            total += (probability - target(label, class)).powi(2);
        }
    }
    total / problem.residual_count() as f64
}

/// ∂(softmax output `class`)/∂(every parameter), in the flat parameter layout.
fn output_gradient(
    network: &Mlp,
    inputs: &[f64],
    hidden: &[f64],
    probabilities: &[f64; 3],
    class: usize,
    row: &mut [f64],
) {
    let input_count = network.input_count();
    let hidden_count = network.hidden_count();
    let hidden_bias_offset = hidden_count * input_count;
    let output_weight_offset = hidden_bias_offset + hidden_count;
    let output_bias_offset = output_weight_offset + Terrain::COUNT * hidden_count;
    // ∂y_c/∂z_j of the softmax.
    let softmax_slope: [f64; 3] = std::array::from_fn(|j| {
        probabilities[class] * (if j == class { 1.0 } else { 0.0 } - probabilities[j])
    });
    for (j, slope) in softmax_slope.iter().enumerate() {
        row[output_bias_offset + j] = *slope;
        for (k, value) in hidden.iter().enumerate().take(hidden_count) {
            row[output_weight_offset + j * hidden_count + k] = slope * value;
        }
    }
    for k in 0..hidden_count {
        let through_output: f64 = (0..Terrain::COUNT)
            .map(|j| softmax_slope[j] * network.output.weights[j * hidden_count + k])
            .sum();
        let gradient = through_output * (1.0 - hidden[k] * hidden[k]);
        row[hidden_bias_offset + k] = gradient;
        for (i, input) in inputs.iter().enumerate() {
            row[k * input_count + i] = gradient * input;
        }
    }
}

fn levenberg_marquardt(
    network: &mut Mlp,
    problem: &Problem,
    initial_damping: f64,
    config: &TrainingConfig,
) -> (u32, f64) {
    let parameter_count = network.parameter_count();
    let residual_count = problem.residual_count();
    let mut parameters = vec![0.0; parameter_count];
    network.copy_parameters_to(&mut parameters);
    let mut candidate = network.clone();
    let mut damping = initial_damping;
    let decay = config.weight_decay;
    let penalty = |parameters: &[f64]| decay * parameters.iter().map(|p| p * p).sum::<f64>();
    let residual_scale = residual_count as f64;
    // Minimised: Σr² + decay·Σθ²; reported and compared with the target: the data MSE alone.
    let mut data_error = mean_squared_error(network, problem);
    let mut current = data_error * residual_scale + penalty(&parameters);
    let mut jacobian = DMatrix::<f64>::zeros(residual_count, parameter_count);
    let mut normal = DMatrix::<f64>::zeros(parameter_count, parameter_count);
    let mut gradient = DVector::<f64>::zeros(parameter_count);
    let mut residuals = DVector::<f64>::zeros(residual_count);
    let mut row = vec![0.0; parameter_count];
    let mut iterations = 0;
    while iterations < config.max_iterations && data_error > config.target_mse {
        iterations += 1;
        for (sample, (inputs, label)) in problem.rows().enumerate() {
            let trace = network.forward(inputs);
            for class in 0..Terrain::COUNT {
                let index = sample * Terrain::COUNT + class;
                residuals[index] = trace.probabilities[class] - target(label, class);
                output_gradient(
                    network,
                    inputs,
                    &trace.hidden,
                    &trace.probabilities,
                    class,
                    &mut row,
                );
                for (entry, value) in jacobian.row_mut(index).iter_mut().zip(&row) {
                    *entry = *value;
                }
            }
        }
        // Jᵀ·J and Jᵀ·r into buffers reused across iterations.
        normal.gemm_tr(1.0, &jacobian, &jacobian, 0.0);
        gradient.gemv_tr(1.0, &jacobian, &residuals, 0.0);
        for (entry, parameter) in gradient.iter_mut().zip(&parameters) {
            *entry += decay * parameter;
        }
        let mut improved = false;
        while damping < 1e12 {
            let mut damped = normal.clone();
            for diagonal in 0..parameter_count {
                damped[(diagonal, diagonal)] += damping + decay;
            }
            let Some(factor) = damped.cholesky() else {
                damping *= 10.0;
                continue;
            };
            let step = factor.solve(&gradient);
            let trial: Vec<f64> = parameters.iter().zip(step.iter()).map(|(p, s)| p - s).collect();
            candidate.set_parameters(&trial);
            let trial_data_error = mean_squared_error(&candidate, problem);
            let trial_error = trial_data_error * residual_scale + penalty(&trial);
            if trial_error.is_finite() && trial_error < current {
                parameters = trial;
                network.set_parameters(&parameters);
                current = trial_error;
                data_error = trial_data_error;
                damping = (damping * 0.1).max(1e-15);
                improved = true;
                break;
            }
            damping *= 10.0;
        }
        if !improved {
            // No damping makes progress: a (local) minimum.
            break;
        }
    }
    (iterations, data_error)
}

fn adam(network: &mut Mlp, problem: &Problem, learning_rate: f64, config: &TrainingConfig) -> (u32, f64) {
    const FIRST_DECAY: f64 = 0.9;
    const SECOND_DECAY: f64 = 0.999;
    const EPSILON: f64 = 1e-8;
    let parameter_count = network.parameter_count();
    let mut parameters = vec![0.0; parameter_count];
    network.copy_parameters_to(&mut parameters);
    let mut first_moment = vec![0.0; parameter_count];
    let mut second_moment = vec![0.0; parameter_count];
    let mut gradient = vec![0.0; parameter_count];
    let mut row = vec![0.0; parameter_count];
    let scale = 2.0 / problem.residual_count() as f64;
    let mut iterations = 0;
    loop {
        gradient.iter_mut().for_each(|value| *value = 0.0);
        let mut total = 0.0;
        for (inputs, label) in problem.rows() {
            let trace = network.forward(inputs);
            for class in 0..Terrain::COUNT {
                let residual = trace.probabilities[class] - target(label, class);
                total += residual * residual;
                output_gradient(
                    network,
                    inputs,
                    &trace.hidden,
                    &trace.probabilities,
                    class,
                    &mut row,
                );
                for (sum, value) in gradient.iter_mut().zip(&row) {
                    *sum += scale * residual * value;
                }
            }
        }
        let current = total / problem.residual_count() as f64;
        if current <= config.target_mse || iterations >= config.max_iterations {
            return (iterations, current);
        }
        iterations += 1;
        let step = f64::from(iterations);
        let first_correction = 1.0 - FIRST_DECAY.powf(step);
        let second_correction = 1.0 - SECOND_DECAY.powf(step);
        for index in 0..parameter_count {
            let g = gradient[index] + scale * config.weight_decay * parameters[index];
            first_moment[index] = FIRST_DECAY * first_moment[index] + (1.0 - FIRST_DECAY) * g;
            second_moment[index] = SECOND_DECAY * second_moment[index] + (1.0 - SECOND_DECAY) * g * g;
            let corrected_first = first_moment[index] / first_correction;
            let corrected_second = second_moment[index] / second_correction;
            parameters[index] -= learning_rate * corrected_first / (corrected_second.sqrt() + EPSILON);
        }
        network.set_parameters(&parameters);
    }
}

#[cfg(test)]
mod tests {
    use protocol::GaitTag;

    use super::*;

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
                phase: 0,
                terrain,
                gait: GaitTag::Flat,
                features: vec![centre + 0.2 * random.normal(), random.normal()],
            });
        }
        windows
    }

    #[test]
    fn gradient_matches_finite_differences() {
        let mut random = SeededRandom::new(4);
        let mut network = Mlp::initialised(3, 4, &mut random);
        let inputs = [0.3, -0.7, 1.1];
        let trace = network.forward(&inputs);
        let mut row = vec![0.0; network.parameter_count()];
        output_gradient(
            &network,
            &inputs,
            &trace.hidden,
            &trace.probabilities,
            1,
            &mut row,
        );
        let mut parameters = vec![0.0; network.parameter_count()];
        network.copy_parameters_to(&mut parameters);
        for index in 0..parameters.len() {
            let mut shifted = parameters.clone();
            shifted[index] += 1e-6;
            network.set_parameters(&shifted);
            let up = network.forward(&inputs).probabilities[1];
            shifted[index] -= 2e-6;
            network.set_parameters(&shifted);
            let down = network.forward(&inputs).probabilities[1];
            let numeric = (up - down) / 2e-6;
            assert!(
                (numeric - row[index]).abs() < 1e-6,
                "parameter {index}: {numeric} vs {}",
                row[index]
            );
        }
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
