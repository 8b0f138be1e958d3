//! The running median: slower than the mean, but it ignores single-sample spikes entirely.

use super::window::{MAXIMUM_WINDOW, SampleWindow, WindowError};

/// Median of the last `window` finite samples (the mean of the two middle ones for an even count).
#[derive(Debug, Clone, PartialEq)]
pub struct RunningMedian {
    window: SampleWindow,
}

impl RunningMedian {
    /// A running median over `window` samples (1..=[`MAXIMUM_WINDOW`]).
    pub fn new(window: usize) -> Result<Self, WindowError> {
        Ok(RunningMedian {
            window: SampleWindow::new(window)?,
        })
    }

    /// Add a sample and return the smoothed value. A non-finite sample is ignored; before any finite sample
    /// arrives the output is 0.
    pub fn push(&mut self, sample: f32) -> f32 {
        self.window.push(sample);
        self.value()
    }

    /// The current smoothed value.
    pub fn value(&self) -> f32 {
        let samples = self.window.samples();
        let count = samples.len();
        if count == 0 {
            return 0.0;
        }
        // Sorted on the stack so the hot path never allocates.
        let mut sorted = [0.0_f32; MAXIMUM_WINDOW];
        sorted[..count].copy_from_slice(samples);
        let sorted = &mut sorted[..count];
        sorted.sort_unstable_by(f32::total_cmp);
        if count % 2 == 1 {
            sorted[count / 2]
        } else {
            0.5 * (sorted[count / 2 - 1] + sorted[count / 2])
        }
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

impl Default for RunningMedian {
    /// The paper's window of 5.
    fn default() -> Self {
        RunningMedian {
            window: SampleWindow::paper(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ignores_a_single_spike() {
        let mut median = RunningMedian::new(5).unwrap();
        for value in [1.0, 1.0, 100.0, 1.0, 1.0] {
            median.push(value);
        }
        assert_eq!(median.value(), 1.0);
    }

    #[test]
    fn even_windows_average_the_middle_pair() {
        let mut median = RunningMedian::new(4).unwrap();
        for value in [4.0, 1.0, 3.0, 2.0] {
            median.push(value);
        }
        assert_eq!(median.value(), 2.5);
        assert_eq!(median.push(f32::NAN), 2.5);
        assert_eq!(RunningMedian::new(1).unwrap().push(7.0), 7.0);
    }
}
