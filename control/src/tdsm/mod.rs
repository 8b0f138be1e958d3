//! Time-delay sensory mapping (TDSM): delayed IMU features, one small MLP per gait phase, training and
//! evaluation.
//!
//! The pipeline is the paper's: a [`DelayLine`] samples the sensor-frame stream every 0.1 s and hands the
//! last N samples of K signals to the network of the phase that just ended; [`train`] fits one network per
//! phase (Levenberg–Marquardt or Adam, seeded); [`evaluate`] tabulates the confusion matrix, the rate per
//! class and per phase. Deciding the terrain over several phases is `crate::terrain`'s job. Everything here
//! is pure: no I/O, no clock, no threads, and classification allocates nothing.

mod dataset;
mod delay_line;
mod evaluation;
mod features;
mod model;
mod network;
mod optimizers;
mod random;
mod sole;
pub mod synthetic;
mod terrain_class;
mod training;

pub use dataset::{Dataset, LabelledWindow, Normalisation, SkipCounts, Split};
pub use delay_line::{DelayLine, PERIOD_TOLERANCE, SkipReason, SlotWindow, WindowContent, slot_of};
pub use evaluation::{ConfusionMatrix, Evaluation, PhaseRate, evaluate};
pub use features::{
    FeatureSpec, FeatureSpecError, LegJoint, MAX_DELAYS, MAX_INPUTS, PAPER_GAIT_PERIOD, Sampling, Signal,
};
pub use model::{ClassifyError, ModelInvalid, PhaseClassifier, TdsmModel};
pub use network::{Classification, Layer, MAX_HIDDEN, Mlp};
pub use random::SeededRandom;
pub use sole::{SoleTilt, loaded_sole_tilt};
pub use terrain_class::{PerTerrain, Terrain};
pub use training::{
    Optimizer, PhaseTrainingReport, TrainingConfig, TrainingError, TrainingReport, train, train_phase,
};
