//! The get-up keyframe tables: this project's own design, tuned in the simulator
//! (docs/experiments/getup.md, `cargo run -p sim --example getup`).
//!
//! Angles follow the NAO's conventions (left side; the right mirrors): HipPitch negative swings the thigh
//! forward, KneePitch positive bends, AnklePitch negative lifts the toes; ShoulderPitch 0 points the arm
//! forward, π/2 down along the body; ShoulderRoll positive takes the left arm out; ElbowRoll negative
//! bends. Stiffness rises at most at the limiter's ramp (2.5 per second), so a first phase shorter than
//! 0.4 s starts softer than its table says.

use std::time::Duration;

use protocol::{Arm, Leg};

use super::{KeyPose, Keyframe, PhaseStiffness};

const fn arm(shoulder_pitch: f32, shoulder_roll: f32, elbow_yaw: f32, elbow_roll: f32) -> Arm<f32> {
    Arm {
        shoulder_pitch,
        shoulder_roll,
        elbow_yaw,
        elbow_roll,
        wrist_yaw: 0.0,
        hand: 0.0,
    }
}

const fn leg(hip_roll: f32, hip_pitch: f32, knee_pitch: f32, ankle_pitch: f32) -> Leg<f32> {
    Leg {
        hip_roll,
        hip_pitch,
        knee_pitch,
        ankle_pitch,
        ankle_roll: 0.0,
    }
}

/// A leg with its AnklePitch and AnkleRoll set so that the sole lies flat on the ground at the keyframe's
/// torso pitch (the left leg; the right mirrors the roll).
const fn flat(hip_roll: f32, hip_pitch: f32, knee_pitch: f32, ankle_pitch: f32, ankle_roll: f32) -> Leg<f32> {
    Leg {
        hip_roll,
        hip_pitch,
        knee_pitch,
        ankle_pitch,
        ankle_roll,
    }
}

const fn pose(hip_yaw_pitch: f32, leg: Leg<f32>, arm: Arm<f32>, head_pitch: f32) -> KeyPose {
    KeyPose {
        hip_yaw_pitch,
        leg,
        arm,
        head_pitch,
    }
}

const fn stiff(legs: f32, arms: f32) -> PhaseStiffness {
    PhaseStiffness { legs, arms }
}

const fn ms(millis: u64) -> Duration {
    Duration::from_millis(millis)
}

/// The crouch both motions end in, upright with the feet flat: the executor's stand transition takes
/// over from here.
const CROUCH: KeyPose = pose(0.0, leg(0.0, -0.7, 1.4, -0.7), arm(1.5, 0.15, -1.2, -0.1), 0.0);

/// From lying face down: the arms sweep out along the ground and push the chest up; the legs fold
/// under the body wide apart (HipYawPitch at its limit, the thighs turned out) and the knees open until
/// the robot kneels on its shins and hands; the feet then turn flat onto their soles (toes pressed down,
/// AnklePitch near its limit) with the weight moving back onto them, a wide squat with the torso leaning
/// forward 0.8 rad. From there it rises in three balanced phases (the IMU pitch fed back into hips and
/// ankles, [`super::BalanceGains`]): up in the wide squat, the legs drawn together under the body, and into
/// the crouch. The poses of the wide squat and the rise keep both soles flat at the torso pitch named by
/// their `torso_pitch` (solved with the leg's kinematics, docs/experiments/getup.md).
pub const FRONT: &[Keyframe] = &[
    Keyframe {
        name: "arms out along the ground",
        pose: pose(0.0, leg(0.0, 0.0, 0.0, 0.0), arm(1.4, 1.3, 0.0, -0.05), 0.0),
        duration: ms(600),
        stiffness: stiff(0.6, 0.8),
        max_tilt: None,
        torso_pitch: None,
    },
    Keyframe {
        name: "arms to the front",
        pose: pose(0.0, leg(0.0, 0.0, 0.0, 0.0), arm(0.0, 1.3, 0.0, -0.05), -0.4),
        duration: ms(600),
        stiffness: stiff(0.6, 0.9),
        max_tilt: None,
        torso_pitch: None,
    },
    Keyframe {
        name: "chest pushed up",
        pose: pose(0.0, leg(0.0, 0.0, 0.0, 0.9), arm(0.0, 0.1, 0.0, -0.05), -0.4),
        duration: ms(700),
        stiffness: stiff(0.8, 1.0),
        max_tilt: Some(1.45),
        torso_pitch: None,
    },
    Keyframe {
        name: "legs folded under, wide",
        pose: pose(-1.14, leg(0.7, -1.5, 2.1, -1.1), arm(0.0, 0.1, 0.0, -0.05), -0.4),
        duration: ms(1000),
        stiffness: stiff(1.0, 1.0),
        max_tilt: Some(1.35),
        torso_pitch: None,
    },
    Keyframe {
        name: "kneeling on the shins",
        pose: pose(-1.14, leg(0.7, -1.5, 1.2, -1.1), arm(0.0, 0.1, 0.0, -0.05), 0.0),
        duration: ms(1000),
        stiffness: stiff(1.0, 1.0),
        max_tilt: Some(1.4),
        torso_pitch: None,
    },
    Keyframe {
        name: "onto flat feet, wide squat",
        pose: pose(
            -1.14,
            flat(0.14, -1.53, 0.78, 0.92, -0.39),
            arm(0.3, 0.1, 0.0, -0.05),
            0.0,
        ),
        duration: ms(1000),
        stiffness: stiff(1.0, 1.0),
        max_tilt: Some(1.05),
        torso_pitch: None,
    },
    Keyframe {
        name: "weight settled on the feet",
        pose: pose(
            -1.14,
            flat(0.14, -1.53, 0.78, 0.92, -0.39),
            arm(0.3, 0.1, 0.0, -0.05),
            0.0,
        ),
        duration: ms(400),
        stiffness: stiff(1.0, 1.0),
        max_tilt: Some(1.05),
        torso_pitch: None,
    },
    Keyframe {
        name: "up in the wide squat",
        pose: pose(
            -1.137,
            flat(0.234, -1.273, 0.928, 0.661, -0.346),
            arm(0.8, 0.15, 0.0, -0.05),
            0.0,
        ),
        duration: ms(800),
        stiffness: stiff(1.0, 1.0),
        max_tilt: Some(0.9),
        torso_pitch: Some(0.6),
    },
    Keyframe {
        name: "higher, hands off the ground",
        pose: pose(
            -0.974,
            flat(0.393, -1.06, 1.173, 0.242, -0.39),
            arm(1.2, 0.15, 0.0, -0.05),
            0.0,
        ),
        duration: ms(800),
        stiffness: stiff(1.0, 1.0),
        max_tilt: Some(0.75),
        torso_pitch: Some(0.4),
    },
    Keyframe {
        name: "legs drawn together",
        pose: pose(
            -0.248,
            flat(0.167, -0.957, 1.541, -0.607, -0.187),
            arm(1.5, 0.15, -1.2, -0.1),
            0.0,
        ),
        duration: ms(1000),
        stiffness: stiff(1.0, 0.8),
        max_tilt: Some(0.5),
        torso_pitch: Some(0.2),
    },
    Keyframe {
        name: "rise to the crouch",
        pose: CROUCH,
        duration: ms(1000),
        stiffness: stiff(1.0, 0.6),
        max_tilt: Some(0.35),
        torso_pitch: Some(0.0),
    },
];

/// From lying face up: chin to chest, the hands press into the ground beside the hips to sit the torso
/// up, the knees tuck with the feet flat, the arms push the hips forward over the feet into a deep squat,
/// and the robot rises into the crouch.
pub const BACK: &[Keyframe] = &[
    Keyframe {
        name: "hands beside the hips",
        pose: pose(0.0, leg(0.0, 0.0, 0.0, 0.0), arm(1.9, 0.2, 0.0, -1.2), 0.5),
        duration: ms(600),
        stiffness: stiff(0.6, 0.8),
        max_tilt: None,
        torso_pitch: None,
    },
    Keyframe {
        name: "sit up on the arms",
        pose: pose(0.0, leg(0.0, -1.5, 0.0, 0.0), arm(2.08, 0.2, 0.0, -0.05), 0.5),
        duration: ms(800),
        stiffness: stiff(1.0, 1.0),
        max_tilt: Some(1.2),
        torso_pitch: None,
    },
    Keyframe {
        name: "knees tucked",
        pose: pose(-0.6, leg(0.3, -1.5, 2.1, -1.1), arm(2.08, 0.2, 0.0, -0.05), 0.5),
        duration: ms(800),
        stiffness: stiff(1.0, 1.0),
        max_tilt: Some(1.2),
        torso_pitch: None,
    },
    Keyframe {
        name: "hips over the feet",
        pose: pose(-0.6, leg(0.3, -1.5, 2.1, -1.1), arm(1.2, 0.2, 0.0, -0.05), 0.5),
        duration: ms(800),
        stiffness: stiff(1.0, 1.0),
        max_tilt: Some(0.9),
        torso_pitch: None,
    },
    Keyframe {
        name: "deep squat",
        pose: pose(0.0, leg(0.0, -1.5, 2.1, -1.1), arm(1.0, 0.15, -1.2, -0.1), 0.0),
        duration: ms(800),
        stiffness: stiff(1.0, 0.8),
        max_tilt: Some(0.8),
        torso_pitch: None,
    },
    Keyframe {
        name: "rise to the crouch",
        pose: CROUCH,
        duration: ms(1200),
        stiffness: stiff(1.0, 0.6),
        max_tilt: Some(0.35),
        torso_pitch: None,
    },
];
