//! The two optimisers behind [`super::training`]: Levenberg–Marquardt on the softmax residuals, and
//! full-batch Adam, both minimising `Σ r² + weight_decay · Σ θ²` and reporting the data MSE alone.
//!
//! The gradient of every softmax output with respect to every parameter is written out by hand
//! ([`output_gradient`]) and checked against finite differences.

use nalgebra::{DMatrix, DVector};

use super::network::Mlp;
use super::terrain_class::Terrain;
use super::training::TrainingConfig;

/// Normalised inputs, row by row, and their labels.
pub(super) struct Problem {
    pub(super) input_count: usize,
    pub(super) inputs: Vec<f64>,
    pub(super) labels: Vec<Terrain>,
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

pub(super) fn levenberg_marquardt(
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

pub(super) fn adam(
    network: &mut Mlp,
    problem: &Problem,
    learning_rate: f64,
    config: &TrainingConfig,
) -> (u32, f64) {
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
    use super::*;
    use crate::tdsm::random::SeededRandom;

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
}
