//! Correction policies: open-loop, hand-tuned linear, and learned per-bin from demonstrations (the playback
//! paper's three methods).
//!
//! A policy maps the smoothed IMU reading to hip corrections (the agent gives each ankle the negated hip
//! value). [`evaluate`] is the one function the agent's executor calls every body cycle; it follows the
//! paper's Algorithm 1, correcting only on every m-th cycle and returning zero in between. [`validate`]
//! checks a policy before it is accepted, [`learn`] fits the per-bin table from demonstration samples, and
//! [`CorrectionClamp`] bounds and counts whatever a policy or a human sends.
//!
//! Everything here is pure: the caller smooths the IMU (see [`crate::smoothing::ImuSmoother`]) and owns
//! the cycle counter.

mod clamp;
mod evaluate;
mod learn;
#[cfg(test)]
mod learn_tests;
mod operator;
mod pairing;
mod table;
mod validate;

pub use clamp::CorrectionClamp;
pub use evaluate::{evaluate, evaluate_feet, input_value, lookup};
pub use learn::{
    BinStatistics, DemonstrationSample, JointFit, LearnError, LearnedPolicy, LearningConfig, SampleSelection,
    learn,
};
pub use operator::{
    HandFit, HandModel, LaggedStep, MAXIMUM_RETENTION, MINIMUM_CORRECTION_VARIANCE, MINIMUM_HAND_STEPS,
    fit_hand,
};
pub use pairing::{ANGLE_RANGE, SensorPairing, angle_pairing, paper_pairing, tilt_pairing};
pub use table::{fill_empty_bins, largest_step, smooth_table};
pub use validate::{MAXIMUM_BINS, MAXIMUM_CORRECTION, PolicyError, validate};

/// Standard gravity, m/s²: the accelerometer range the paper bins is ±2 g.
pub const STANDARD_GRAVITY: f32 = 9.80665;

/// The paper's bin count: one bin per value of the old NAO's 8-bit accelerometer.
pub const PAPER_BIN_COUNT: usize = 256;

/// The paper's demonstration scaling γ: a full pad deflection is 0.1 rad of hip correction.
pub const PAPER_GAMMA: f32 = 0.1;
