//! The one model of the NAO's body that the controller, the simulator and the UI share: the NAO H25
//! (V5/V6) link lengths, masses and inertias, joint limits and named poses, as plain data.
//!
//! Everything here is data with its unit and source (and a few `const` helpers); nothing steps, keeps state
//! or talks to the world, so the crate depends on `protocol` (for the joint types and the joint limits) and
//! nothing else. Lengths and masses are `f64` exact decimal figures; the simulator narrows them to `f32`
//! (every figure narrows to the same `f32` as its decimal literal would). Poses are `f32`
//! [`Joints`](protocol::Joints), the type on the wire. Frames follow the NAO: x forward, y left, z up;
//! left-side values, mirrored in y for the right. The figures' sources are listed in `docs/nao.md` (Body).
//!
//! - [`dimensions`]: leg and arm link lengths ([`NAO_LEG`], [`NAO_ARM`]), neck, shoulders, IMU, the foot's sole box and FSRs.
//! - [`mass`]: mass, centre of mass and inertia of every link the simulator builds.
//! - [`joint_limits`]: the joint ranges, re-exported from `protocol` (they are part of the wire contract).
//! - [`poses`]: the simulator's initial pose, the executor's stand arms and sit pose, the walk engine's sit.
//! - [`urdf`]: the model as a URDF (text for Foxglove and URDF readers) and its kinematic tree as data.

pub mod dimensions;
pub mod mass;
pub mod poses;
pub mod urdf;

pub use dimensions::{ArmDimensions, LegDimensions, NAO_ARM, NAO_LEG, Position};
pub use mass::{Inertia, LinkInertia};

/// The NAO's joint position limits, in radians.
///
/// They are defined in `protocol::limits` because the agent clamps every target to them before it reaches
/// a motor, which makes them part of the wire contract; this module is where to find them with the rest of
/// the model. The simulator uses them as its joint stops and the leg kinematics checks its solutions
/// against them.
pub mod joint_limits {
    pub use protocol::limits::{JOINT_LIMITS, Range, limit};
}

#[cfg(test)]
mod tests;
