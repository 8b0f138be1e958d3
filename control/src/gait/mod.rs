//! The TDSM paper's cycloid pendulum-function gait and the D-H inverse kinematics of the NAO leg.
//!
//! [`trajectory`] turns [`protocol::GaitParameters`] and a time into sole poses in the waist frame (eq. 1
//! and 2), [`kinematics`] turns sole poses into the five joints of each leg and back, [`coupled`] adds the
//! shared 45° HipYawPitch joint so a foot can turn (yaw IK), [`denavit_hartenberg`]
//! is the paper's Table 1 model that checks them, [`parameters`] holds the shipped parameter sets and their
//! validation, [`steps`] plans the steps of a steered walk (step length in x and y, turn), and [`phase`] divides a period into the phases the terrain classifiers use. Everything is
//! pure `f64` arithmetic without allocation.

pub mod coupled;
pub mod denavit_hartenberg;
pub mod kinematics;
pub mod parameters;
pub mod phase;
pub mod steps;
pub mod trajectory;

pub use kinematics::{FootPose, KinematicsError, LegDimensions, NAO_LEG, forward, inverse};
pub use parameters::{
    GaitError, default_flat_program, default_parameters, joints_at, paper_parameters, standing_joints,
    validate,
};
pub use phase::{phase_at, position_of};
pub use trajectory::{FootTargets, foot_targets, half_period};
