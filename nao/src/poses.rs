//! Named poses of the NAO as data, in radians (hands 0 = closed .. 1 = open).
//!
//! The three programs that hold fixed poses use different stands and sits, so each pose is named for its
//! user: the simulator starts in [`INITIAL`]; the executor stands with [`stand`] (the walk engine's computed
//! stance plus [`STAND_LEFT_ARM`]) and sits in [`SIT`]; the walk engine sits down into [`WALK_SIT_LEG`].
//! Left arm values are given; the right arm mirrors roll and yaw ([`mirror_arm`]). Every pose lies within
//! [`crate::joint_limits::JOINT_LIMITS`] (tested).

use protocol::{Arm, Joints, Leg, LegJoints};

/// The right arm that mirrors `left`: shoulder roll, elbow yaw and elbow roll change sign.
pub const fn mirror_arm(left: Arm<f32>) -> Arm<f32> {
    Arm {
        shoulder_roll: -left.shoulder_roll,
        elbow_yaw: -left.elbow_yaw,
        elbow_roll: -left.elbow_roll,
        ..left
    }
}

/// Both legs in the same pose (the joint conventions make a symmetric pose equal numbers on both sides).
pub const fn both_legs<T: Copy>(leg: Leg<T>) -> LegJoints<T> {
    LegJoints {
        left: leg,
        right: leg,
    }
}

/// A whole-body pose: head straight, HipYawPitch at 0, the given left arm (mirrored to the right) and legs.
pub const fn body(left_arm: Arm<f32>, legs: LegJoints<f32>) -> Joints<f32> {
    Joints {
        head_yaw: 0.0,
        head_pitch: 0.0,
        left_arm,
        right_arm: mirror_arm(left_arm),
        hip_yaw_pitch: 0.0,
        legs,
    }
}

/// Knee bend of the simulator's initial pose, rad. The hips and ankles take minus half of it each (−0.4,
/// 0.8, −0.4), which keeps the torso upright and the soles flat.
pub const INITIAL_KNEE: f32 = 0.8;

/// The simulator's arms in the initial pose, which they keep (they are rigid there): hanging down,
/// slightly away from the body.
pub const INITIAL_LEFT_ARM: Arm<f32> = Arm {
    shoulder_pitch: 1.50,
    shoulder_roll: 0.10,
    elbow_yaw: -1.20,
    elbow_roll: -0.10,
    wrist_yaw: 0.0,
    hand: 0.0,
};

/// The pose the simulator starts in and holds until the first command: knees bent [`INITIAL_KNEE`], torso
/// upright, soles flat, arms hanging ([`INITIAL_LEFT_ARM`]).
///
/// Its centre of mass stands 1.55 cm behind the middle of the soles (0.7 cm in front of the ankles), like
/// the walk engine's stance that the executor stands in. On +5° that leaves 3.7 cm of heel, and a 1.25 N·s
/// push backwards tips it over. Leaning the shins 0.1 rad forward (hip −0.3, ankle −0.5) would centre it,
/// but the first command of every walk would then jump 1.5 cm back to the walk's stance, which felled the
/// uphill walk of `sim/tests/walking.rs`. So the two stances must move together
/// (docs/experiments/standing-still.md).
pub const INITIAL: Joints<f32> = body(
    INITIAL_LEFT_ARM,
    both_legs(Leg {
        hip_roll: 0.0,
        hip_pitch: -(INITIAL_KNEE / 2.0),
        knee_pitch: INITIAL_KNEE,
        ankle_pitch: -(INITIAL_KNEE / 2.0),
        ankle_roll: 0.0,
    }),
);

/// The executor's arms while standing: hanging down, a little further out than [`INITIAL_LEFT_ARM`].
pub const STAND_LEFT_ARM: Arm<f32> = Arm {
    shoulder_pitch: 1.5,
    shoulder_roll: 0.15,
    elbow_yaw: -1.2,
    elbow_roll: -0.1,
    wrist_yaw: 0.0,
    hand: 0.0,
};

/// The executor's stand pose around `legs`, which come from the walk engine's stance (computed from the
/// default gait, so walking starts and ends without a jump): arms [`STAND_LEFT_ARM`].
pub const fn stand(legs: LegJoints<f32>) -> Joints<f32> {
    body(STAND_LEFT_ARM, legs)
}

/// The executor's arms in the sit pose: forward on the thighs.
pub const SIT_LEFT_ARM: Arm<f32> = Arm {
    shoulder_pitch: 0.9,
    shoulder_roll: 0.1,
    elbow_yaw: -1.2,
    elbow_roll: -0.5,
    wrist_yaw: 0.0,
    hand: 0.0,
};

/// The executor's sit legs: the NAO's crouched rest.
pub const SIT_LEG: Leg<f32> = Leg {
    hip_roll: 0.0,
    hip_pitch: -0.9,
    knee_pitch: 2.1,
    ankle_pitch: -1.18,
    ankle_roll: 0.0,
};

/// The executor's sit (crouch) pose, from which stiffness can safely be removed.
pub const SIT: Joints<f32> = body(SIT_LEFT_ARM, both_legs(SIT_LEG));

/// The walk engine's sit-down target for each leg: a deep crouch with flat feet (hip + knee + ankle
/// pitch = 0). In `f64` because the gait computes in `f64`.
pub const WALK_SIT_LEG: Leg<f64> = Leg {
    hip_roll: 0.0,
    hip_pitch: -0.85,
    knee_pitch: 2.0,
    ankle_pitch: -1.15,
    ankle_roll: 0.0,
};
