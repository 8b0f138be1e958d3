//! Joint position limits of the NAO V5/V6 (H25), in radians.
//!
//! The leg, head and arm limits are Aldebaran's published ranges (docs/nao.md, "Body"). The agent
//! clamps every target to these before it reaches a motor, and the simulator uses them as its joint stops.

use crate::joints::{Arm, JointId, Joints, Leg, LegJoints};

/// An allowed range, `min <= max`, in radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Lowest allowed value.
    pub min: f32,
    /// Highest allowed value.
    pub max: f32,
}

impl Range {
    const fn degrees(min: f32, max: f32) -> Self {
        Range {
            min: min * std::f32::consts::PI / 180.0,
            max: max * std::f32::consts::PI / 180.0,
        }
    }

    /// Whether `value` lies within the range (NaN never does).
    pub fn contains(&self, value: f32) -> bool {
        value >= self.min && value <= self.max
    }

    /// `value` clamped into the range. NaN stays NaN: callers reject it before clamping.
    pub fn clamp(&self, value: f32) -> f32 {
        value.clamp(self.min, self.max)
    }
}

const fn arm(shoulder_roll: Range, elbow_roll: Range) -> Arm<Range> {
    Arm {
        shoulder_pitch: Range::degrees(-119.5, 119.5),
        shoulder_roll,
        elbow_yaw: Range::degrees(-119.5, 119.5),
        elbow_roll,
        wrist_yaw: Range::degrees(-104.5, 104.5),
        hand: Range { min: 0.0, max: 1.0 },
    }
}

/// The NAO's joint limits.
pub const JOINT_LIMITS: Joints<Range> = Joints {
    head_yaw: Range::degrees(-119.5, 119.5),
    head_pitch: Range::degrees(-38.5, 29.5),
    left_arm: arm(Range::degrees(-18.0, 76.0), Range::degrees(-88.5, -2.0)),
    right_arm: arm(Range::degrees(-76.0, 18.0), Range::degrees(2.0, 88.5)),
    hip_yaw_pitch: Range::degrees(-65.62, 42.44),
    legs: LegJoints {
        left: Leg {
            hip_roll: Range::degrees(-21.74, 45.29),
            hip_pitch: Range::degrees(-88.00, 27.73),
            knee_pitch: Range::degrees(-5.29, 121.04),
            ankle_pitch: Range::degrees(-68.15, 52.86),
            ankle_roll: Range::degrees(-22.79, 44.06),
        },
        right: Leg {
            hip_roll: Range::degrees(-45.29, 21.74),
            hip_pitch: Range::degrees(-88.00, 27.73),
            knee_pitch: Range::degrees(-5.90, 121.47),
            ankle_pitch: Range::degrees(-67.97, 53.40),
            ankle_roll: Range::degrees(-44.06, 22.80),
        },
    },
};

/// The limit of one joint.
pub fn limit(joint: JointId) -> Range {
    JOINT_LIMITS.get(joint)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_range_is_ordered_and_legs_mirror() {
        for joint in JointId::ALL {
            let range = limit(joint);
            assert!(range.min < range.max, "{}", joint.name());
        }
        let legs = JOINT_LIMITS.legs;
        assert!((legs.left.hip_roll.min + legs.right.hip_roll.max).abs() < 1e-6);
        assert!(!legs.left.knee_pitch.contains(f32::NAN));
    }
}
