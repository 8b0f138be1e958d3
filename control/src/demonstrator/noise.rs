//! A small seeded Gaussian noise source, so the demonstrator's hand tremor is reproducible for a seed.

/// SplitMix64 with a Box–Muller transform: deterministic standard-normal samples from a seed.
#[derive(Debug, Clone, PartialEq)]
pub struct NormalNoise {
    state: u64,
    spare: Option<f64>,
}

impl NormalNoise {
    /// A generator seeded with `seed`; the same seed always gives the same sequence.
    pub fn new(seed: u64) -> Self {
        NormalNoise {
            state: seed,
            spare: None,
        }
    }

    fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut mixed = self.state;
        mixed = (mixed ^ (mixed >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        mixed = (mixed ^ (mixed >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        mixed ^ (mixed >> 31)
    }

    /// A uniform sample in (0, 1], never exactly zero so the logarithm below stays finite.
    fn uniform(&mut self) -> f64 {
        ((self.next_u64() >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    /// A standard-normal sample.
    pub fn sample(&mut self) -> f64 {
        if let Some(spare) = self.spare.take() {
            return spare;
        }
        let radius = (-2.0 * self.uniform().ln()).sqrt();
        let angle = std::f64::consts::TAU * self.uniform();
        self.spare = Some(radius * angle.sin());
        radius * angle.cos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn is_reproducible_and_roughly_standard() {
        let mut first = NormalNoise::new(7);
        let mut second = NormalNoise::new(7);
        let samples: Vec<f64> = (0..20_000).map(|_| first.sample()).collect();
        assert!(samples.iter().all(|&value| value == second.sample()));
        let mean = samples.iter().sum::<f64>() / samples.len() as f64;
        let variance = samples.iter().map(|value| (value - mean).powi(2)).sum::<f64>() / samples.len() as f64;
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((variance - 1.0).abs() < 0.05, "variance {variance}");
        assert_ne!(NormalNoise::new(8).sample(), NormalNoise::new(7).sample());
    }
}
