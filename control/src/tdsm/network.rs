//! The per-phase classifier: a one-hidden-layer perceptron (tanh) with a softmax over the three terrains.
//!
//! The forward pass is written out by hand and keeps its activations in fixed-size stack arrays, so a
//! classification allocates nothing. Training (in `training`) works on the same parameters through a flat
//! view: hidden weights row by row, hidden biases, output weights row by row, output biases.

use serde::{Deserialize, Serialize};

use super::features::MAX_INPUTS;
use super::random::SeededRandom;
use super::terrain_class::{PerTerrain, Terrain};

/// The most hidden units a network may have.
pub const MAX_HIDDEN: usize = 64;

/// A fully connected layer: `outputs = weights · inputs + biases`, weights stored row by row.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Layer {
    /// Width of the input.
    pub input_count: usize,
    /// Width of the output.
    pub output_count: usize,
    /// `output_count` rows of `input_count` weights.
    pub weights: Vec<f64>,
    /// One bias per output.
    pub biases: Vec<f64>,
}

impl Layer {
    fn zeros(input_count: usize, output_count: usize) -> Layer {
        Layer {
            input_count,
            output_count,
            weights: vec![0.0; input_count * output_count],
            biases: vec![0.0; output_count],
        }
    }

    fn check(&self, name: &str) -> Result<(), String> {
        if self.weights.len() != self.input_count * self.output_count {
            return Err(format!(
                "{name}.weights has {} values, expected {} × {}",
                self.weights.len(),
                self.output_count,
                self.input_count
            ));
        }
        if self.biases.len() != self.output_count {
            return Err(format!(
                "{name}.biases has {} values, expected {}",
                self.biases.len(),
                self.output_count
            ));
        }
        if let Some(bad) = self.weights.iter().chain(&self.biases).find(|v| !v.is_finite()) {
            return Err(format!("{name} holds the non-finite value {bad}"));
        }
        Ok(())
    }
}

/// Class probabilities from one network, summing to 1.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Classification {
    /// Probability of each class.
    pub probabilities: PerTerrain<f64>,
}

impl Classification {
    /// The most probable class (ties go to the earlier class in table order).
    pub fn terrain(&self) -> Terrain {
        let mut best = Terrain::Uphill;
        for terrain in Terrain::ALL {
            if self.probabilities.get(terrain) > self.probabilities.get(best) {
                best = terrain;
            }
        }
        best
    }

    /// Probability of the most probable class.
    pub fn confidence(&self) -> f64 {
        self.probabilities.get(self.terrain())
    }
}

/// One phase's network.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mlp {
    /// Inputs to the tanh hidden layer.
    pub hidden: Layer,
    /// Hidden layer to the three class scores.
    pub output: Layer,
}

/// Intermediate values of one forward pass, kept for back-propagation.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ForwardTrace {
    pub hidden: [f64; MAX_HIDDEN],
    pub probabilities: [f64; Terrain::COUNT],
}

impl Mlp {
    /// A network with Xavier-uniform weights drawn from `random`, zero biases.
    pub fn initialised(input_count: usize, hidden_count: usize, random: &mut SeededRandom) -> Mlp {
        let mut network = Mlp {
            hidden: Layer::zeros(input_count, hidden_count),
            output: Layer::zeros(hidden_count, Terrain::COUNT),
        };
        for layer in [&mut network.hidden, &mut network.output] {
            let limit = (6.0 / (layer.input_count + layer.output_count) as f64).sqrt();
            for weight in &mut layer.weights {
                *weight = random.uniform_in(-limit, limit);
            }
        }
        network
    }

    /// Width of the input layer.
    pub fn input_count(&self) -> usize {
        self.hidden.input_count
    }

    /// Number of hidden units.
    pub fn hidden_count(&self) -> usize {
        self.hidden.output_count
    }

    /// Check shapes, size limits and finiteness; the message names the offending part.
    pub fn validate(&self) -> Result<(), String> {
        self.hidden.check("hidden")?;
        self.output.check("output")?;
        if self.input_count() == 0 || self.input_count() > MAX_INPUTS {
            return Err(format!(
                "has {} inputs, expected 1..={MAX_INPUTS}",
                self.input_count()
            ));
        }
        if self.hidden_count() == 0 || self.hidden_count() > MAX_HIDDEN {
            return Err(format!(
                "has {} hidden units, expected 1..={MAX_HIDDEN}",
                self.hidden_count()
            ));
        }
        if self.output.input_count != self.hidden_count() || self.output.output_count != Terrain::COUNT {
            return Err(format!(
                "output layer is {}→{}, expected {}→{}",
                self.output.input_count,
                self.output.output_count,
                self.hidden_count(),
                Terrain::COUNT
            ));
        }
        Ok(())
    }

    /// Classify normalised inputs. `inputs` must be `input_count()` long (extra values are ignored,
    /// missing ones read as 0). Allocates nothing.
    pub fn classify(&self, inputs: &[f64]) -> Classification {
        let trace = self.forward(inputs);
        let [uphill, flat, downhill] = trace.probabilities;
        Classification {
            probabilities: PerTerrain {
                uphill,
                flat,
                downhill,
            },
        }
    }

    pub(crate) fn forward(&self, inputs: &[f64]) -> ForwardTrace {
        let input_count = self.hidden.input_count;
        let hidden_count = self.hidden.output_count.min(MAX_HIDDEN);
        let mut hidden = [0.0; MAX_HIDDEN];
        for (unit, activation) in hidden.iter_mut().enumerate().take(hidden_count) {
            let row = &self.hidden.weights[unit * input_count..(unit + 1) * input_count];
            let sum: f64 = row.iter().zip(inputs).map(|(weight, input)| weight * input).sum();
            *activation = (sum + self.hidden.biases[unit]).tanh();
        }
        let mut scores = [0.0; Terrain::COUNT];
        for (class, score) in scores.iter_mut().enumerate() {
            let row = &self.output.weights[class * hidden_count..(class + 1) * hidden_count];
            let sum: f64 = row
                .iter()
                .zip(&hidden)
                .map(|(weight, value)| weight * value)
                .sum();
            *score = sum + self.output.biases[class];
        }
        ForwardTrace {
            hidden,
            probabilities: softmax(scores),
        }
    }

    /// How many trainable values the network has.
    pub fn parameter_count(&self) -> usize {
        self.hidden.weights.len()
            + self.hidden.biases.len()
            + self.output.weights.len()
            + self.output.biases.len()
    }

    /// Write the parameters into `flat` (hidden weights, hidden biases, output weights, output biases).
    pub fn copy_parameters_to(&self, flat: &mut [f64]) {
        let parts = [
            &self.hidden.weights,
            &self.hidden.biases,
            &self.output.weights,
            &self.output.biases,
        ];
        let mut offset = 0;
        for part in parts {
            let end = (offset + part.len()).min(flat.len());
            flat[offset..end].copy_from_slice(&part[..end - offset]);
            offset = end;
        }
    }

    /// Read the parameters back from a flat slice in [`Mlp::copy_parameters_to`]'s layout.
    pub fn set_parameters(&mut self, flat: &[f64]) {
        let mut offset = 0;
        let parts = [
            &mut self.hidden.weights,
            &mut self.hidden.biases,
            &mut self.output.weights,
            &mut self.output.biases,
        ];
        for part in parts {
            let end = (offset + part.len()).min(flat.len());
            part[..end - offset].copy_from_slice(&flat[offset..end]);
            offset = end;
        }
    }
}

/// Numerically stable softmax.
fn softmax(scores: [f64; Terrain::COUNT]) -> [f64; Terrain::COUNT] {
    let largest = scores.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let exponentials = scores.map(|score| (score - largest).exp());
    let total: f64 = exponentials.iter().sum();
    exponentials.map(|value| value / total)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn probabilities_sum_to_one_and_parameters_round_trip() {
        let mut random = SeededRandom::new(1);
        let network = Mlp::initialised(21, 10, &mut random);
        assert_eq!(network.validate(), Ok(()));
        assert_eq!(network.parameter_count(), 21 * 10 + 10 + 10 * 3 + 3);
        let inputs: Vec<f64> = (0..21).map(|i| f64::from(i) * 0.1 - 1.0).collect();
        let result = network.classify(&inputs);
        let p = result.probabilities;
        assert!((p.uphill + p.flat + p.downhill - 1.0).abs() < 1e-12);
        let mut flat = vec![0.0; network.parameter_count()];
        network.copy_parameters_to(&mut flat);
        let mut copy = Mlp::initialised(21, 10, &mut random);
        assert_ne!(copy, network);
        copy.set_parameters(&flat);
        assert_eq!(copy, network);
    }

    #[test]
    fn a_hand_set_network_picks_the_class_it_was_built_for() {
        let mut network = Mlp {
            hidden: Layer::zeros(1, 1),
            output: Layer::zeros(1, 3),
        };
        network.hidden.weights[0] = 1.0;
        // Positive input → uphill, negative → downhill.
        network.output.weights = vec![5.0, 0.0, -5.0];
        network.output.biases = vec![0.0, 1.0, 0.0];
        assert_eq!(network.classify(&[2.0]).terrain(), Terrain::Uphill);
        assert_eq!(network.classify(&[-2.0]).terrain(), Terrain::Downhill);
        assert_eq!(network.classify(&[0.0]).terrain(), Terrain::Flat);
    }

    #[test]
    fn validation_names_shape_errors_and_nan() {
        let mut random = SeededRandom::new(2);
        let mut network = Mlp::initialised(4, 3, &mut random);
        network.output.biases.push(0.0);
        assert!(network.validate().unwrap_err().contains("output.biases"));
        let mut network = Mlp::initialised(4, 3, &mut random);
        network.hidden.weights[2] = f64::NAN;
        assert!(network.validate().unwrap_err().contains("NaN"));
    }
}
