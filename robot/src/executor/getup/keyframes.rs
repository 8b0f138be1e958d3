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

use super::{KeyPose, Keyframe, LyingSide, PhaseStiffness, SidePose};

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
        right: None,
    }
}

/// A pose whose right side has its own posture (`right_leg`, `right_arm`, written as for the left side:
/// the same numbers are the same posture, [`super::SidePose`]).
const fn sided(
    hip_yaw_pitch: f32,
    (leg, arm): (Leg<f32>, Arm<f32>),
    (right_leg, right_arm): (Leg<f32>, Arm<f32>),
    head_pitch: f32,
) -> KeyPose {
    KeyPose {
        hip_yaw_pitch,
        leg,
        arm,
        head_pitch,
        right: Some(SidePose {
            leg: right_leg,
            arm: right_arm,
        }),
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
pub const FRONT: &[Keyframe] = &FRONT_FRAMES;

const FRONT_FRAMES: [Keyframe; 11] = [
    Keyframe {
        name: "arms out along the ground",
        pose: pose(0.0, leg(0.0, 0.0, 0.0, 0.0), arm(1.4, 1.3, 0.0, -0.05), 0.0),
        duration: ms(600),
        stiffness: stiff(0.6, 0.8),
        max_tilt: None,
        torso_pitch: None,
        lying: None,
    },
    Keyframe {
        name: "arms to the front",
        pose: pose(0.0, leg(0.0, 0.0, 0.0, 0.0), arm(0.0, 1.3, 0.0, -0.05), -0.4),
        duration: ms(600),
        stiffness: stiff(0.6, 0.9),
        max_tilt: None,
        torso_pitch: None,
        lying: None,
    },
    Keyframe {
        name: "chest pushed up",
        pose: pose(0.0, leg(0.0, 0.0, 0.0, 0.9), arm(0.0, 0.1, 0.0, -0.05), -0.4),
        duration: ms(700),
        stiffness: stiff(0.8, 1.0),
        max_tilt: Some(1.45),
        torso_pitch: None,
        lying: None,
    },
    Keyframe {
        name: "legs folded under, wide",
        pose: pose(-1.14, leg(0.7, -1.5, 2.1, -1.1), arm(0.0, 0.1, 0.0, -0.05), -0.4),
        duration: ms(1000),
        stiffness: stiff(1.0, 1.0),
        max_tilt: Some(1.35),
        torso_pitch: None,
        lying: None,
    },
    Keyframe {
        name: "kneeling on the shins",
        pose: pose(-1.14, leg(0.7, -1.5, 1.2, -1.1), arm(0.0, 0.1, 0.0, -0.05), 0.0),
        duration: ms(1000),
        stiffness: stiff(1.0, 1.0),
        max_tilt: Some(1.4),
        torso_pitch: None,
        lying: None,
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
        lying: None,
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
        lying: None,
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
        lying: None,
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
        lying: None,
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
        lying: None,
    },
    Keyframe {
        name: "rise to the crouch",
        pose: CROUCH,
        duration: ms(1000),
        stiffness: stiff(1.0, 0.6),
        max_tilt: Some(0.35),
        torso_pitch: Some(0.0),
        lying: None,
    },
];

/// From lying face up: roll over onto the front ([`ROLL`]), then the front motion ([`FRONT`]). Sitting up
/// and bringing the hips over the feet from the back failed in every way tried (docs/experiments/getup.md):
/// seated, the torso is too low for the soles to lie flat.
pub const BACK: &[Keyframe] = &BACK_FRAMES;

const BACK_FRAMES: [Keyframe; ROLL.len() + FRONT_FRAMES.len()] = chain(ROLL, FRONT_FRAMES);

/// `first` then `second`, as one table (`N` must be their lengths' sum, checked when compiling).
const fn chain<const A: usize, const B: usize, const N: usize>(
    first: [Keyframe; A],
    second: [Keyframe; B],
) -> [Keyframe; N] {
    assert!(
        A > 0 && A + B == N,
        "the chained table's length is the sum of its parts'"
    );
    let mut table = [first[0]; N];
    let mut index = 0;
    while index < A {
        table[index] = first[index];
        index += 1;
    }
    while index < N {
        table[index] = second[index - A];
        index += 1;
    }
    table
}

/// The roll from the back onto the front, over the right side: three phases that wind the limbs up
/// with the torso still flat, three that throw it onto its right side and over (the legs and arms on the
/// two sides doing different things), and a soft phase lying on the front whose end checks, from the
/// IMU, that the robot now lies on its front. While it turns, the abort tilt waits for that checkpoint
/// (the torso passes head-down attitudes on the ground). Found by a scripted search in the simulator,
/// scored on the true roll on seeds 1–10 (docs/experiments/getup.md; the search script was not kept),
/// not designed by hand: the numbers have no meaning beyond that table.
pub const ROLL: [Keyframe; 7] = [
    Keyframe {
        name: "wound up: left knee in, right leg and arm out",
        pose: sided(
            -0.41,
            (
                flat(-1.64, -0.08, 0.42, 0.93, -0.45),
                arm(0.76, 0.66, -0.75, -0.63),
            ),
            (leg(0.77, -1.57, 1.14, 0.74), arm(-0.34, -0.85, 1.62, -0.45)),
            -0.08,
        ),
        duration: ms(500),
        stiffness: stiff(1.0, 1.0),
        max_tilt: None,
        torso_pitch: None,
        lying: None,
    },
    Keyframe {
        name: "wound up: legs straight, arms low",
        pose: pose(
            -0.36,
            leg(-0.36, 0.28, -0.12, 0.06),
            arm(1.29, 0.06, -0.15, -1.21),
            -0.23,
        ),
        duration: ms(450),
        stiffness: stiff(1.0, 1.0),
        max_tilt: None,
        torso_pitch: None,
        lying: None,
    },
    Keyframe {
        name: "wound up: left thigh up, right leg back",
        pose: sided(
            -0.07,
            (flat(1.06, -1.32, 0.88, 0.33, 0.94), arm(0.91, 0.94, 0.23, -0.5)),
            (leg(0.43, -1.57, 0.39, 0.62), arm(-0.23, 1.21, -0.1, -0.36)),
            -0.65,
        ),
        duration: ms(600),
        stiffness: stiff(1.0, 1.0),
        max_tilt: None,
        torso_pitch: None,
        lying: None,
    },
    Keyframe {
        name: "onto the right side",
        pose: sided(
            -0.2,
            (
                flat(-1.08, 0.36, 0.87, 0.83, -0.08),
                arm(0.28, 1.11, -0.75, -0.45),
            ),
            (leg(0.77, -1.45, 1.25, 0.36), arm(-0.04, -0.46, 1.52, -1.26)),
            -0.29,
        ),
        duration: ms(500),
        stiffness: stiff(1.0, 1.0),
        max_tilt: None,
        torso_pitch: None,
        lying: None,
    },
    Keyframe {
        name: "over the right side",
        pose: pose(
            -0.5,
            leg(-0.8, 0.46, 0.13, -0.04),
            arm(1.16, -0.25, -0.52, -1.32),
            -0.23,
        ),
        duration: ms(800),
        stiffness: stiff(1.0, 1.0),
        max_tilt: None,
        torso_pitch: None,
        lying: None,
    },
    Keyframe {
        name: "face down, the legs drawn under",
        pose: sided(
            -0.22,
            (flat(0.35, -1.26, 0.69, 0.33, 0.85), arm(0.82, 1.21, -0.3, -0.67)),
            (leg(0.24, -1.52, 0.45, 0.69), arm(-0.23, 0.92, -0.62, -1.15)),
            -0.57,
        ),
        duration: ms(500),
        stiffness: stiff(1.0, 1.0),
        max_tilt: None,
        torso_pitch: None,
        lying: None,
    },
    Keyframe {
        name: "lying on the front",
        pose: pose(0.0, leg(0.0, 0.0, 0.0, 0.0), arm(1.4, 0.3, 0.0, -0.05), 0.0),
        duration: ms(1200),
        stiffness: stiff(0.4, 0.4),
        max_tilt: None,
        torso_pitch: None,
        lying: Some(LyingSide::Front),
    },
];
