//! The two optimisers behind [`super::training`]: Levenberg–Marquardt on the softmax residuals, and
//! full-batch Adam, both minimising `Σ r² + weight_decay · Σ θ²` and reporting the data MSE alone.
//!
//! The gradient of every softmax output with respect to every parameter is written out by hand
//! ([`output_gradient`]) and checked against finite differences.

use nalgebra::{DMatrix, DMatrixView, DVector};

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

/// Rows per sample in the reduced Jacobian (three softmax residuals carry two degrees of freedom).
const REDUCED_ROWS: usize = 2;
/// L of the Cholesky factor L·Lᵀ = [[2, 1], [1, 2]]: L = [[√2, 0], [1/√2, √(3/2)]].
const L_00: f64 = std::f64::consts::SQRT_2;
const L_10: f64 = std::f64::consts::FRAC_1_SQRT_2;
const L_11: f64 = 1.224_744_871_391_589;

/// Jᵀ·J and Jᵀ·r of the softmax residuals, in buffers reused across iterations.
///
/// The softmax outputs sum to one, so per sample the third residual and its gradient are minus the sum
/// of the other two: Σ_c g_c g_cᵀ = [g₀ g₁]·M·[g₀ g₁]ᵀ with M = [[2, 1], [1, 2]] = L·Lᵀ. Two weighted
/// rows per sample (the columns of [g₀ g₁]·L) give exactly the same Jᵀ·J and Jᵀ·r with a third less
/// work. They are stored as the columns of Jᵀ, so each is written contiguously, and Jᵀ·J goes through
/// `gemm` (blocked matrixmultiply) rather than `gemm_tr` (one dot product per entry).
struct NormalEquations {
    jacobian_transposed: DMatrix<f64>,
    residuals: DVector<f64>,
    normal: DMatrix<f64>,
    gradient: DVector<f64>,
    first_row: Vec<f64>,
    second_row: Vec<f64>,
}

impl NormalEquations {
    fn new(parameter_count: usize, sample_count: usize) -> NormalEquations {
        let reduced_count = sample_count * REDUCED_ROWS;
        NormalEquations {
            jacobian_transposed: DMatrix::zeros(parameter_count, reduced_count),
            residuals: DVector::zeros(reduced_count),
            normal: DMatrix::zeros(parameter_count, parameter_count),
            gradient: DVector::zeros(parameter_count),
            first_row: vec![0.0; parameter_count],
            second_row: vec![0.0; parameter_count],
        }
    }

    fn compute(&mut self, network: &Mlp, problem: &Problem) {
        let (parameter_count, reduced_count) = self.jacobian_transposed.shape();
        for (sample, (inputs, label)) in problem.rows().enumerate() {
            let trace = network.forward(inputs);
            let residual = |class| trace.probabilities[class] - target(label, class);
            let (first, second) = (residual(0), residual(1));
            for (class, row) in [(0, &mut self.first_row), (1, &mut self.second_row)] {
                output_gradient(network, inputs, &trace.hidden, &trace.probabilities, class, row);
            }
            let column = sample * REDUCED_ROWS;
            self.residuals[column] = L_00 * first + L_10 * second;
            self.residuals[column + 1] = L_11 * second;
            let storage = self.jacobian_transposed.as_mut_slice();
            let (upper, lower) = storage[column * parameter_count..(column + REDUCED_ROWS) * parameter_count]
                .split_at_mut(parameter_count);
            for ((upper, lower), (g0, g1)) in upper
                .iter_mut()
                .zip(lower.iter_mut())
                .zip(self.first_row.iter().zip(&self.second_row))
            {
                *upper = L_00 * g0 + L_10 * g1;
                *lower = L_11 * g1;
            }
        }
        let jacobian = DMatrixView::from_slice_with_strides(
            self.jacobian_transposed.as_slice(),
            reduced_count,
            parameter_count,
            parameter_count,
            1,
        );
        self.normal.gemm(1.0, &self.jacobian_transposed, &jacobian, 0.0);
        self.gradient
            .gemv(1.0, &self.jacobian_transposed, &self.residuals, 0.0);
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
    let mut equations = NormalEquations::new(parameter_count, problem.labels.len());
    let mut iterations = 0;
    while iterations < config.max_iterations && data_error > config.target_mse {
        iterations += 1;
        equations.compute(network, problem);
        let (normal, gradient) = (&equations.normal, &mut equations.gradient);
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
            let step = factor.solve(gradient);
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
    #[test]
    fn the_reduced_normal_equations_equal_the_full_three_row_ones() {
        let mut random = SeededRandom::new(11);
        let network = Mlp::initialised(3, 4, &mut random);
        let labels = [Terrain::Uphill, Terrain::Flat, Terrain::Downhill, Terrain::Flat];
        let inputs: Vec<f64> = (0..labels.len() * 3).map(|_| random.normal()).collect();
        let problem = Problem {
            input_count: 3,
            inputs,
            labels: labels.to_vec(),
        };
        let parameter_count = network.parameter_count();
        let mut full = DMatrix::<f64>::zeros(problem.residual_count(), parameter_count);
        let mut full_residuals = DVector::<f64>::zeros(problem.residual_count());
        let mut row = vec![0.0; parameter_count];
        for (sample, (inputs, label)) in problem.rows().enumerate() {
            let trace = network.forward(inputs);
            for class in 0..Terrain::COUNT {
                output_gradient(
                    &network,
                    inputs,
                    &trace.hidden,
                    &trace.probabilities,
                    class,
                    &mut row,
                );
                full.row_mut(sample * 3 + class).copy_from_slice(&row);
                full_residuals[sample * 3 + class] = trace.probabilities[class] - target(label, class);
            }
        }
        let mut equations = NormalEquations::new(parameter_count, labels.len());
        equations.compute(&network, &problem);
        let expected_normal = full.transpose() * &full;
        let expected_gradient = full.transpose() * &full_residuals;
        assert!(
            (&equations.normal - &expected_normal).amax() < 1e-12,
            "{}",
            equations.normal
        );
        assert!((&equations.gradient - &expected_gradient).amax() < 1e-12);
        assert!(
            expected_normal.amax() > 1e-3,
            "the test needs a non-trivial Jacobian"
        );
    }
}
