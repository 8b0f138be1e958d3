//! Ground truth of the feet: where each sole is along the course, on which segment, and whether it
//! touches the ground. Terrain recognition is scored against the terrain under the stance foot (both feet
//! in double support), not under the torso, because the front foot reaches a slope a foot length before
//! the torso does. Truth only: no controller reads it.

use rapier3d::math::Vector;
use rapier3d::prelude::PhysicsWorld;
use serde::{Deserialize, Serialize};

use crate::body::{LEG_JOINT_COUNT, RobotHandles};
use crate::course::{Course, Profile, SegmentKind};
use crate::model;

/// A sole whose lowest corner is at most this far above the ground under it counts as touching, m. The
/// gaits lift the swing foot 20 mm; the contact solver lets a loaded sole sink a millimetre or two.
pub const CONTACT_CLEARANCE: f64 = 0.005;

/// One foot's truth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FootTruth {
    /// Distance along the course surface to the point under the sole's centre, m.
    pub distance: f64,
    /// Kind of the course segment under the sole's centre.
    pub segment_kind: SegmentKind,
    /// Lowest sole corner above the ground under it, m (negative = pressed in).
    pub clearance: f64,
}

impl Default for FootTruth {
    /// A foot on flat ground at the start, in contact (what a log from before feet were recorded means).
    fn default() -> Self {
        FootTruth {
            distance: 0.0,
            segment_kind: SegmentKind::Flat,
            clearance: 0.0,
        }
    }
}

impl FootTruth {
    /// Whether the sole touches the ground ([`CONTACT_CLEARANCE`]).
    pub fn in_contact(&self) -> bool {
        self.clearance <= CONTACT_CLEARANCE
    }
}

/// Both feet, left then right.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FeetTruth {
    /// Left foot.
    pub left: FootTruth,
    /// Right foot.
    pub right: FootTruth,
}

impl FeetTruth {
    /// The terrain under the stance foot: the foot in contact in single support; in double support, or
    /// with neither foot down (a fall, a hop), the foot further along the course, the one the weight is
    /// moving onto. So the terrain changes when the first foot lands on a new segment and stays changed.
    pub fn stance_terrain(&self) -> SegmentKind {
        let (left, right) = (self.left, self.right);
        match (left.in_contact(), right.in_contact()) {
            (true, false) => left.segment_kind,
            (false, true) => right.segment_kind,
            _ if left.distance >= right.distance => left.segment_kind,
            _ => right.segment_kind,
        }
    }
}

/// Measure both feet.
pub fn feet_truth(
    world: &PhysicsWorld,
    robot: &RobotHandles,
    profile: &Profile,
    course: &Course,
) -> FeetTruth {
    let foot = |side: usize| -> FootTruth {
        let Some(body) = robot
            .legs
            .get(side)
            .and_then(|leg| world.bodies.get(leg.bodies[LEG_JOINT_COUNT - 1]))
        else {
            return FootTruth::default();
        };
        let side_sign = if side == 0 { 1.0 } else { -1.0 };
        let (half, centre) = (model::FOOT_HALF_EXTENTS, model::FOOT_BOX_CENTRE);
        let mut clearance = f64::INFINITY;
        for sx in [-1.0, 1.0] {
            for sy in [-1.0, 1.0] {
                let corner = Vector::new(
                    centre.x + sx * half.x,
                    centre.y * side_sign + sy * half.y,
                    centre.z - half.z,
                );
                let world_corner = body.position().transform_point(corner);
                let ground = profile.height_at(f64::from(world_corner.x));
                clearance = clearance.min(f64::from(world_corner.z) - ground);
            }
        }
        let sole =
            body.position()
                .transform_point(Vector::new(centre.x, centre.y * side_sign, centre.z - half.z));
        let x = f64::from(sole.x);
        let piece = profile.piece_at(x);
        FootTruth {
            distance: profile.distance_at(x),
            segment_kind: course
                .segments()
                .get(piece.segment)
                .map_or(SegmentKind::Flat, |segment| segment.kind),
            clearance,
        }
    };
    FeetTruth {
        left: foot(0),
        right: foot(1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn foot(distance: f64, segment_kind: SegmentKind, clearance: f64) -> FootTruth {
        FootTruth {
            distance,
            segment_kind,
            clearance,
        }
    }

    #[test]
    fn the_stance_foot_s_terrain_is_the_truth() {
        let flat_stance = foot(1.0, SegmentKind::Flat, 0.0);
        let swing_over_slope = foot(1.1, SegmentKind::Uphill, 0.02);
        let feet = FeetTruth {
            left: flat_stance,
            right: swing_over_slope,
        };
        assert_eq!(feet.stance_terrain(), SegmentKind::Flat);
        // The swing foot lands on the slope: double support, the front foot's terrain.
        let feet = FeetTruth {
            right: foot(1.1, SegmentKind::Uphill, 0.001),
            ..feet
        };
        assert_eq!(feet.stance_terrain(), SegmentKind::Uphill);
        // The rear foot lifts: the slope foot stands alone.
        let feet = FeetTruth {
            left: foot(1.0, SegmentKind::Flat, 0.03),
            ..feet
        };
        assert_eq!(feet.stance_terrain(), SegmentKind::Uphill);
    }
}
