//! Deciding the terrain from per-phase classifications with hysteresis and a dwell time, online.
//!
//! [`TerrainRecognizer`] runs on the station's step: sensor frames in, a classification at every slot
//! boundary and a decision that only changes on accumulated evidence ([`TerrainDecider`]), so one
//! misclassified phase never makes the gait flap. [`OnlineScore`] measures a run: per-phase rate, detection
//! delay after a terrain change (in slots, seconds and metres with [`detection_delays`]), and false
//! switches.

mod decider;
mod metrics;
mod recognizer;
mod timed;

pub use crate::tdsm::Terrain;
pub use decider::{
    DEFAULT_DISTURBANCE_HOLD_PHASES, DEFAULT_DISTURBANCE_RATE_LIMIT, DeciderConfig, DeciderConfigError,
    TerrainDecider,
};
pub use metrics::{OnlinePhase, OnlineScore, debounce_truth};
pub use recognizer::{PhaseResult, RecognitionCounts, RecognitionError, RecognitionEvent, TerrainRecognizer};
pub use timed::{DetectionDelay, TimedSlot, detection_delays, quantile};
