//! The walk request with velocity: what an operator's sticks, keys or a scripted operator ask the walking
//! robot to do, and the limits the agent holds it to.
//!
//! The station sends it as [`crate::StationDatagram::WalkVelocity`] while the operator steers (latest value
//! wins, like the live corrections). The agent clamps it to [`WALK_VELOCITY_LIMITS`], applies it at the
//! gait's next step with [`WALK_ACCELERATION_LIMITS`], and, when the datagrams stop arriving, lets it decay
//! to zero: a robot whose station went quiet steps in place. A gait started with no request walks at its
//! parameters' own speed straight ahead (the cruise every batch tool uses) until the first request arrives.
//! Playback programs replay a recorded straight walk and ignore the request.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A body velocity in the robot's own frame (x forward, y left, z up).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct WalkVelocity {
    /// Forward speed, m/s (negative walks backwards).
    pub forward: f32,
    /// Sideways speed, m/s, positive to the robot's left.
    pub left: f32,
    /// Turn rate about the vertical, rad/s, positive turning left (counter-clockwise seen from above).
    pub turn: f32,
}

impl WalkVelocity {
    /// Standing still in place (the walk keeps stepping).
    pub const ZERO: WalkVelocity = WalkVelocity {
        forward: 0.0,
        left: 0.0,
        turn: 0.0,
    };

    /// Whether every value is finite.
    pub fn is_finite(&self) -> bool {
        self.forward.is_finite() && self.left.is_finite() && self.turn.is_finite()
    }

    /// Each component clamped into `limits`; a non-finite component becomes 0.
    pub fn clamped(self, limits: &WalkVelocityLimits) -> WalkVelocity {
        let bound = |value: f32, range: [f32; 2]| {
            if value.is_finite() {
                value.clamp(range[0], range[1])
            } else {
                0.0
            }
        };
        WalkVelocity {
            forward: bound(self.forward, limits.forward),
            left: bound(self.left, limits.left),
            turn: bound(self.turn, limits.turn),
        }
    }
}

/// The range of each component of a [`WalkVelocity`], `[minimum, maximum]`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct WalkVelocityLimits {
    /// m/s.
    pub forward: [f32; 2],
    /// m/s.
    pub left: [f32; 2],
    /// rad/s.
    pub turn: [f32; 2],
}

/// What the agent accepts: forward −0.1..0.15 m/s, sideways ±0.08 m/s, turn ±0.5 rad/s (about 29°/s). The
/// default gait's own speed is 0.1 m/s; every corner of these limits is reachable within the joint limits
/// at the default gait's timing (a test in `control::walk` checks it).
pub const WALK_VELOCITY_LIMITS: WalkVelocityLimits = WalkVelocityLimits {
    forward: [-0.1, 0.15],
    left: [-0.08, 0.08],
    turn: [-0.5, 0.5],
};

/// How much the executed velocity may change from one step (half walk period) to the next: forward and
/// sideways in m/s, turn in rad/s.
pub const WALK_ACCELERATION_LIMITS: WalkVelocity = WalkVelocity {
    forward: 0.04,
    left: 0.04,
    turn: 0.2,
};

/// The longest validity a walk request may claim; a station that says longer gets this.
pub const MAXIMUM_WALK_REQUEST_VALIDITY_MS: u32 = 1000;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requests_are_clamped_and_nan_becomes_zero() {
        let wild = WalkVelocity {
            forward: 3.0,
            left: f32::NAN,
            turn: -9.0,
        };
        let clamped = wild.clamped(&WALK_VELOCITY_LIMITS);
        assert_eq!(
            clamped,
            WalkVelocity {
                forward: 0.15,
                left: 0.0,
                turn: -0.5
            }
        );
        assert!(!wild.is_finite() && clamped.is_finite());
    }
}
