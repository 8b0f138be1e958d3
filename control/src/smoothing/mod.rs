//! Running-mean and running-median smoothers with a fixed window, as the playback paper applies to the
//! sensor readings before a correction policy sees them.
//!
//! The paper compared mean and median smoothers with windows of 5 and 10 at 50 Hz and chose the mean of 5:
//! it filters the noise well enough, costs less, and still lets a real change through within a tenth of a
//! second. Both smoothers here keep their samples in a fixed array ([`MAXIMUM_WINDOW`] long), so pushing a
//! sample never allocates. They are causal: the output is the mean or median of the *last* `window` samples,
//! because a live controller cannot wait for the samples that would centre the window as the paper's offline
//! figure does. That costs `(window − 1) / 2` samples of delay (two samples, 24 ms at 83 Hz, for the default).

mod imu;
mod running_mean;
mod running_median;
mod window;

pub use imu::{ImuSmoother, SmoothingKind};
pub use running_mean::RunningMean;
pub use running_median::RunningMedian;
pub use window::{MAXIMUM_WINDOW, SampleWindow, WindowError};

/// The paper's window: a running mean of 5 samples.
pub const DEFAULT_WINDOW: usize = 5;
