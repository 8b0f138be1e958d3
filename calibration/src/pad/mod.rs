//! Gamepad calibration per controller UUID: centre, range, deadband, expo and reverse per axis.
//!
//! Sticks differ: their centre drifts, their range is rarely the full ±1, and an operator may want the
//! response softened near the centre. Each of the four axes that carry a correction (left and right stick,
//! sideways and forward/back) gets an [`AxisCalibration`], and a pad's four make a [`PadCalibration`]. All
//! known pads live in one [`PadCalibrations`] file keyed by the controller's UUID, so a pad calibrated once
//! is recognised the next time it is plugged in. A pad with no entry is *uncalibrated* and the station sends
//! nothing from it.
//!
//! The shaping applied to a raw value, in order: centre and range normalise it to −1..1 (each side of the
//! centre scaled separately, so an off-centre stick still reaches ±1); the deadband zeroes small values and
//! rescales the rest so the output stays continuous; expo `y = e·x³ + (1−e)·x` softens the centre; reverse
//! flips the sign.

mod axis;
mod measure;
mod store;

pub use axis::{AxisCalibration, AxisValueError, DEFAULT_DEADBAND, DEFAULT_EXPO};
pub use measure::{AxisMeasurement, MINIMUM_SWEEP, MeasureError};
pub use store::{PadAxes, PadCalibration, PadCalibrations};
