//! The gamepad's pure side: what a pad sample looks like, the seam every pad goes through, the scripted
//! demonstrator as a pad, and the mapping from a sample to what the station sends.
//!
//! - [`PadSample`]: the latest-value sample any pad source produces (calibrated handle tilts, deadman,
//!   emergency stop, connection), and [`PadProblems`], the values it refused;
//! - [`PadSource`]: the seam (a real pad in the station, [`ScriptedPad`] here, [`NoPad`] without one);
//! - [`PadCorrector`]: nothing for an uncalibrated pad, a latched emergency stop, or a
//!   [`protocol::HipCorrection`] scaled by γ that is zero whenever the deadman is released, the pad is
//!   disconnected or the sample is stale.
//!
//! The device adapters (gilrs, evdev motion sensors) live in the station; batch tools drive the same
//! corrector with the scripted pad, so a scripted demonstration takes exactly a real pad's path.

mod corrector;
mod sample;
mod scripted;
mod source;

pub use corrector::{PadCorrector, PadMapping, PadOutput};
pub use sample::{PadProblems, PadSample};
pub use scripted::ScriptedPad;
pub use source::{NoPad, PadSource};
