//! Real handle tilt from a pad's motion sensors, read as Linux evdev devices.
//!
//! DualSense and DualShock 4 pads expose a second evdev device named "… Motion Sensors"; a Wii Remote and
//! its Nunchuk (the playback paper's own hardware) expose accelerometer devices through `hid-wiimote`.
//! Their accelerometers give the handle's attitude relative to gravity. The pieces:
//! - [`parse_evtest`] reads recorded device samples in `evtest` text format (the fixtures in
//!   `tests/fixtures/evdev/`), so every step after the device is tested without one;
//! - [`MotionTracker`] low-pass filters the accelerometer, computes roll and pitch, and reports them
//!   relative to the attitude captured when the deadman is pressed, scaled so that `full_scale` radians is
//!   a full handle deflection;
//! - [`MotionPad`] (Linux) finds the devices, reads them on threads and replaces a button source's handle
//!   tilts with the motion tilts.
//!
//! The pad frame used here: X to the operator's right, Y forward (away from the operator), Z up. Rolling the
//! handle to the right is positive roll, tilting its far end down is positive (forward) pitch.

mod axes;
mod evtest;
#[cfg(target_os = "linux")]
mod live;
#[cfg(test)]
mod tests;
mod tracker;

pub use axes::{AxisSource, MotionAxes, MotionDevice};
pub use evtest::{EvtestError, EvtestRecording, MotionEvent, parse_evtest};
#[cfg(target_os = "linux")]
pub use live::MotionPad;
pub use tracker::{MotionConfig, MotionTracker};
