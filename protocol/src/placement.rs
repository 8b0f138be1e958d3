//! Foot-placement corrections: moving the next swing foot's landing point, beside the hip corrections.
//!
//! The playback paper's follow-up (corrective feedback as feet displacement) corrected a walk by where the
//! feet land rather than only by how the hips lean. A [`FootPlacement`] is that displacement, in the waist
//! frame, of the landing point of whichever foot swings next; the agent moves the swing foot there through
//! the leg's inverse kinematics while it is in the air and never drags a loaded foot
//! (`control::walk::placement`). [`FootTerms`] is the hand-tuned law that asks for one from the torso
//! angles and rates, as in a capture-point step.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use crate::program::LinearTerm;

/// The largest forward or backward landing-point displacement, m (about a third of the recorded stride).
pub const MAXIMUM_FORWARD_PLACEMENT: f32 = 0.04;

/// The largest sideways landing-point displacement, m, outwards from the walk's own track.
pub const MAXIMUM_SIDEWAYS_PLACEMENT: f32 = 0.03;

/// The largest inward displacement, m: the feet are 10 cm apart and must not meet.
pub const MAXIMUM_INWARD_PLACEMENT: f32 = 0.01;

/// Where the next swing foot should land relative to where the walk would put it, m, waist frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
pub struct FootPlacement {
    /// Forward (+) or backward (−).
    pub forward: f32,
    /// To the robot's left (+) or right (−).
    pub left: f32,
}

impl FootPlacement {
    /// No displacement.
    pub const ZERO: FootPlacement = FootPlacement {
        forward: 0.0,
        left: 0.0,
    };

    /// Whether both values are finite.
    pub fn is_finite(&self) -> bool {
        self.forward.is_finite() && self.left.is_finite()
    }

    /// Forward within ±[`MAXIMUM_FORWARD_PLACEMENT`], sideways within ±[`MAXIMUM_SIDEWAYS_PLACEMENT`];
    /// non-finite values become 0. The inward bound depends on the foot and is applied by the agent.
    pub fn bounded(self) -> FootPlacement {
        let bound = |value: f32, limit: f32| {
            if value.is_finite() {
                value.clamp(-limit, limit)
            } else {
                0.0
            }
        };
        FootPlacement {
            forward: bound(self.forward, MAXIMUM_FORWARD_PLACEMENT),
            left: bound(self.left, MAXIMUM_SIDEWAYS_PLACEMENT),
        }
    }

    /// The sum of two displacements.
    pub fn plus(self, other: FootPlacement) -> FootPlacement {
        FootPlacement {
            forward: self.forward + other.forward,
            left: self.left + other.left,
        }
    }
}

/// A linear foot-placement law: each displacement is the sum of two linear terms (for example the torso
/// angle and its rate), in metres per unit of the sensor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct FootTerms {
    /// Terms of the forward displacement.
    pub forward: [LinearTerm; 2],
    /// Terms of the leftward displacement.
    pub left: [LinearTerm; 2],
}
