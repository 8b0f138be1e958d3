//! The fixed-capacity ring of recent samples that both running smoothers share.

/// The largest window a smoother accepts. Windows longer than this would add more delay than a balance
/// correction can tolerate (32 samples is 0.4 s at 83 Hz).
pub const MAXIMUM_WINDOW: usize = 32;

/// A window length that cannot be used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("smoothing window {window} is outside 1..={MAXIMUM_WINDOW}")]
pub struct WindowError {
    /// The rejected window length.
    pub window: usize,
}

/// The last `window` finite samples, oldest overwritten first.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleWindow {
    samples: [f32; MAXIMUM_WINDOW],
    window: usize,
    next: usize,
    filled: usize,
}

impl SampleWindow {
    /// An empty window of `window` samples.
    pub fn new(window: usize) -> Result<Self, WindowError> {
        if window == 0 || window > MAXIMUM_WINDOW {
            return Err(WindowError { window });
        }
        Ok(SampleWindow {
            samples: [0.0; MAXIMUM_WINDOW],
            window,
            next: 0,
            filled: 0,
        })
    }

    /// An empty window of the paper's length, [`super::DEFAULT_WINDOW`].
    pub fn paper() -> Self {
        SampleWindow {
            samples: [0.0; MAXIMUM_WINDOW],
            window: super::DEFAULT_WINDOW,
            next: 0,
            filled: 0,
        }
    }

    /// The configured window length.
    pub fn window(&self) -> usize {
        self.window
    }

    /// Add a sample. A non-finite sample is refused (returns `false`) and leaves the window unchanged, so one
    /// NaN from a sensor cannot poison the next `window` outputs.
    pub fn push(&mut self, sample: f32) -> bool {
        if !sample.is_finite() {
            return false;
        }
        self.samples[self.next] = sample;
        self.next = (self.next + 1) % self.window;
        self.filled = (self.filled + 1).min(self.window);
        true
    }

    /// The samples currently held, in no particular order.
    pub fn samples(&self) -> &[f32] {
        &self.samples[..self.filled]
    }

    /// Whether no sample has been accepted yet.
    pub fn is_empty(&self) -> bool {
        self.filled == 0
    }

    /// Forget every sample.
    pub fn clear(&mut self) {
        self.next = 0;
        self.filled = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refuses_bad_windows_and_non_finite_samples() {
        assert_eq!(SampleWindow::new(0), Err(WindowError { window: 0 }));
        assert!(SampleWindow::new(MAXIMUM_WINDOW + 1).is_err());
        let mut window = SampleWindow::new(3).unwrap();
        assert!(!window.push(f32::NAN));
        assert!(!window.push(f32::INFINITY));
        assert!(window.is_empty());
        for value in [1.0, 2.0, 3.0, 4.0] {
            assert!(window.push(value));
        }
        let mut held = window.samples().to_vec();
        held.sort_by(f32::total_cmp);
        assert_eq!(held, vec![2.0, 3.0, 4.0]);
        window.clear();
        assert!(window.is_empty());
    }
}
