//! The gamepad: a gilrs thread publishing the latest calibrated sample, behind the [`PadSource`] seam.
//!
//! Everything that decides lives in small pure pieces so that tests need no device (the sample, the
//! source seam, the corrector and the scripted pad are in `control::pad`, shared with the batch tools):
//! - [`PadState`] turns pad events (connect, disconnect, axis, button) into the latest [`PadSample`],
//!   applying the per-controller calibration and ignoring NaN, out-of-range and hot-plug-settling values;
//! - [`PadCorrector`] turns a sample into what the station sends: nothing for an uncalibrated pad, a latched
//!   emergency stop, or a [`protocol::HipCorrection`] scaled by γ that is zero whenever the deadman is
//!   released, the pad is disconnected or the sample is stale;
//! - [`motion`] reads real tilt from a pad's motion sensors (Linux evdev), parsed by pure functions.
//!
//! The adapters around them are thin: [`GilrsPad`] runs the gilrs thread, [`ScriptedPad`] wraps the
//! scripted demonstrator from `control`, [`NoPad`] stands in when there is no pad or no udev.

mod buttons;
mod files;
pub mod foot;
mod gilrs_thread;
pub mod motion;
mod state;
#[cfg(test)]
mod tests;

pub use buttons::{PadButton, PadButtons, StickAxis};
pub use control::pad::{
    NoPad, PadCorrector, PadMapping, PadOutput, PadProblems, PadSample, PadSource, ScriptedPad,
};
pub use files::{CALIBRATION_FILE, default_calibration_path, load_calibrations};
pub use gilrs_thread::{GilrsPad, PadUnavailable};
pub use state::{PadEvent, PadState, SETTLING_TIME};
