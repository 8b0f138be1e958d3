//! The vocabulary and the wires between the NAO control station and its robot-side agent.
//!
//! This crate holds the named-joint types, the sensor and command frames, the station↔agent messages with
//! their version and schema handshake, and the LoLA MessagePack codec (the QUIC transport is the `link` crate). It is *not* a place for
//! decisions: gaits, classifiers and policies live in `control`, and nothing here reads a clock or a socket.

pub mod body;
pub mod control;
pub mod joints;
pub mod limits;
pub mod log_form;
pub mod lola;
pub mod messages;
pub mod placement;
pub mod program;
pub mod schema;
pub mod sensors;
pub mod state;
pub mod steering;
pub mod wire;

pub use body::{Actuation, BodyKind, BodySensors, RobotConfig, RobotIdentity};
pub use control::{ControlCause, ControlNotice, short_fingerprint};
pub use joints::{Arm, JOINT_COUNT, JointId, Joints, Leg, LegJoints, Side};
pub use messages::*;
pub use placement::{FootPlacement, FootTerms};
pub use program::*;
pub use schema::schema_hash;
pub use sensors::*;
pub use state::*;
pub use steering::{
    MAXIMUM_WALK_REQUEST_VALIDITY_MS, WALK_ACCELERATION_LIMITS, WALK_VELOCITY_LIMITS, WalkVelocity,
    WalkVelocityLimits,
};
