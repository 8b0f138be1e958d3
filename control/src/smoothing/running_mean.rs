//! The running mean: the paper's chosen smoother.

use super::window::{SampleWindow, WindowError};

/// Mean of the last `window` finite samples.
#[derive(Debug, Clone, PartialEq)]
pub struct RunningMean {
    window: SampleWindow,
}

impl RunningMean {
    /// A running mean over `window` samples (1..=[`super::MAXIMUM_WINDOW`]).
    pub fn new(window: usize) -> Result<Self, WindowError> {
        Ok(RunningMean {
            window: SampleWindow::new(window)?,
        })
    }

    /// Add a sample and return the smoothed value. A non-finite sample is ignored; before any finite sample
    /// arrives the output is 0, which for a correction input means "no correction".
    pub fn push(&mut self, sample: f32) -> f32 {
        self.window.push(sample);
        self.value()
    }

    /// The current smoothed value.
    pub fn value(&self) -> f32 {
        let samples = self.window.samples();
        if samples.is_empty() {
            return 0.0;
        }
        // Summed afresh each time (at most 32 additions) rather than kept as a running sum, so rounding
        // error never accumulates over an hour-long walk and replay stays bit-exact from any starting point.
        let sum: f64 = samples.iter().map(|&value| f64::from(value)).sum();
        (sum / samples.len() as f64) as f32
    }

    /// The configured window length.
    pub fn window(&self) -> usize {
        self.window.window()
    }

    /// Forget every sample.
    pub fn clear(&mut self) {
        self.window.clear();
    }
}

impl Default for RunningMean {
    /// The paper's window of 5.
    fn default() -> Self {
        RunningMean {
            window: SampleWindow::paper(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn averages_the_last_samples() {
        let mut mean = RunningMean::new(5).unwrap();
        assert_eq!(mean.value(), 0.0);
        assert_eq!(mean.push(5.0), 5.0);
        assert_eq!(mean.push(1.0), 3.0);
        for value in [1.0, 1.0, 1.0, 1.0] {
            mean.push(value);
        }
        // The 5.0 has left the window.
        assert_eq!(mean.value(), 1.0);
        assert_eq!(mean.push(f32::NAN), 1.0);
    }

    #[test]
    fn reduces_alternating_noise() {
        let mut mean = RunningMean::new(5).unwrap();
        let mut worst: f32 = 0.0;
        for step in 0..100 {
            let noise = if step % 2 == 0 { 0.5 } else { -0.5 };
            let output = mean.push(2.0 + noise);
            if step >= 5 {
                worst = worst.max((output - 2.0).abs());
            }
        }
        assert!(worst <= 0.1 + 1e-6, "residual noise {worst}");
    }
}
