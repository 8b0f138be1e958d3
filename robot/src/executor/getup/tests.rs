//! The get-up motion on its own: interpolation, checkpoints, the side from the IMU, the tables' limits.

use super::*;
use protocol::JointId;
use protocol::limits::JOINT_LIMITS;

const LIMB_STILL: Duration = Duration::from_millis(12);

fn imu(roll: f32, pitch: f32) -> Imu {
    let mut imu = Imu::default();
    imu.angles.roll = roll;
    imu.angles.pitch = pitch;
    imu
}

#[test]
fn every_keyframe_lies_within_the_joint_limits_and_the_rate_limit() {
    let max_speed = crate::limits::DEFAULT_MAX_JOINT_SPEED;
    for motion in [FRONT, BACK] {
        let mut previous = crate::executor::poses::stand_pose();
        let mut rolling = motion.iter().any(|frame| frame.lying.is_some());
        for frame in motion {
            let joints = frame.pose.joints();
            for joint in JointId::ALL {
                let value = joints.get(joint);
                assert!(
                    JOINT_LIMITS.get(joint).contains(value),
                    "{}: {}",
                    frame.name,
                    joint.name()
                );
                // Smoothstep's peak speed is 1.5 times the mean; a phase from lying (the first) starts
                // from wherever the robot lies, so only the later ones are bounded here. The roll's
                // phases (those up to its lying checkpoint) are exempt: they throw the limbs, their
                // targets move faster than the limiter lets the joints follow, and they were tuned
                // with the limiter shaping them (slowed to the limit, the roll fails: 0 of 10).
                if frame.name != motion[0].name && !rolling {
                    let speed = 1.5 * (value - previous.get(joint)).abs() / frame.duration.as_secs_f32();
                    assert!(
                        speed <= max_speed,
                        "{}: {} at {speed:.2} rad/s",
                        frame.name,
                        joint.name()
                    );
                }
            }
            previous = joints;
            rolling &= frame.lying.is_none();
        }
        let last = motion.last().and_then(|frame| frame.max_tilt);
        assert!(
            last.is_some_and(|tilt| tilt < 0.5),
            "the last phase must check for upright"
        );
    }
}

#[test]
fn the_side_comes_from_the_pitch_and_the_tilt_ignores_the_roll_when_lying() {
    let config = GetUpConfig::default();
    assert_eq!(lying_side(&imu(0.0, 1.5), &config), Some(LyingSide::Front));
    assert_eq!(lying_side(&imu(2.9, -1.5), &config), Some(LyingSide::Back));
    assert_eq!(lying_side(&imu(1.5, 0.0), &config), None);
    assert_eq!(lying_side(&imu(0.0, 0.2), &config), None);
    assert_eq!(lying_side(&imu(0.0, f32::NAN), &config), None);
    // Lying, the roll is noise: the tilt stays a quarter turn.
    let quarter = std::f32::consts::FRAC_PI_2;
    assert!((torso_tilt(&imu(2.5, quarter)) - quarter).abs() < 1e-3);
    assert!((torso_tilt(&imu(0.3, 0.4)) - (0.3f32.cos() * 0.4f32.cos()).acos()).abs() < 1e-6);
    assert_eq!(torso_tilt(&imu(f32::NAN, 0.0)), 0.0);
}

const TEST_MOTION: &[Keyframe] = &[
    Keyframe {
        name: "first",
        pose: KeyPose {
            hip_yaw_pitch: 0.0,
            leg: Leg {
                hip_roll: 0.1,
                hip_pitch: -1.0,
                knee_pitch: 1.0,
                ankle_pitch: 0.0,
                ankle_roll: 0.0,
            },
            arm: nao::poses::STAND_LEFT_ARM,
            head_pitch: 0.0,
            right: None,
        },
        duration: Duration::from_millis(1000),
        stiffness: PhaseStiffness { legs: 0.7, arms: 0.5 },
        max_tilt: Some(1.0),
        torso_pitch: None,
        lying: None,
    },
    Keyframe {
        name: "second",
        pose: KeyPose {
            hip_yaw_pitch: 0.0,
            leg: Leg {
                hip_roll: 0.0,
                hip_pitch: 0.0,
                knee_pitch: 0.0,
                ankle_pitch: 0.0,
                ankle_roll: 0.0,
            },
            arm: nao::poses::STAND_LEFT_ARM,
            head_pitch: 0.0,
            right: None,
        },
        duration: Duration::from_millis(500),
        stiffness: PhaseStiffness { legs: 1.0, arms: 0.5 },
        max_tilt: Some(0.3),
        torso_pitch: None,
        lying: None,
    },
];

#[test]
fn a_motion_interpolates_mirrors_checks_and_ends() {
    let config = GetUpConfig::default();
    let start = Duration::from_secs(10);
    let mut motion = GetUp::start(LyingSide::Front, TEST_MOTION, start, Joints::splat(0.0));
    assert_eq!(
        motion.step(start + Duration::from_millis(500), &imu(0.0, 1.5), &config),
        GetUpStep::Running
    );
    // Halfway through smoothstep is halfway in angle; the right leg mirrors the roll.
    let halfway = motion.actuation();
    assert!((halfway.position.legs.left.hip_pitch + 0.5).abs() < 1e-5);
    assert!((halfway.position.legs.right.hip_roll + 0.05).abs() < 1e-5);
    assert_eq!(halfway.stiffness.legs.left.knee_pitch, 0.7);
    assert_eq!(halfway.stiffness.left_arm.shoulder_pitch, 0.5);
    // The first checkpoint passes at 0.9 rad and the second phase runs from the first pose.
    assert_eq!(
        motion.step(start + Duration::from_millis(1000), &imu(0.0, 0.9), &config),
        GetUpStep::Running
    );
    assert_eq!(motion.phase(), Some("second"));
    assert_eq!(
        motion.step(start + Duration::from_millis(1250), &imu(0.0, 0.5), &config),
        GetUpStep::Running
    );
    assert!((motion.actuation().position.legs.left.knee_pitch - 0.5).abs() < 1e-5);
    assert_eq!(
        motion.step(start + Duration::from_millis(1500), &imu(0.0, 0.2), &config),
        GetUpStep::Done
    );
}

#[test]
fn a_torso_that_does_not_follow_fails_the_checkpoint_or_the_abort_tilt() {
    let config = GetUpConfig::default();
    let start = Duration::ZERO;
    let mut motion = GetUp::start(LyingSide::Back, TEST_MOTION, start, Joints::splat(0.0));
    assert_eq!(
        motion.step(start + LIMB_STILL, &imu(0.0, 1.5), &config),
        GetUpStep::Running
    );
    match motion.step(start + Duration::from_millis(1000), &imu(0.0, 1.4), &config) {
        GetUpStep::Failed(failure) => {
            assert_eq!((failure.phase, failure.limit), ("first", 1.0));
            assert!(failure.to_string().contains("\"first\": tilt 80°"), "{failure}");
        }
        other => panic!("expected a failed checkpoint, got {other:?}"),
    }
    let mut rolled = GetUp::start(LyingSide::Back, TEST_MOTION, start, Joints::splat(0.0));
    assert!(matches!(
        rolled.step(start + LIMB_STILL, &imu(0.0, config.abort_tilt + 0.1), &config),
        GetUpStep::Failed(_)
    ));
}

#[test]
fn stillness_needs_a_quiet_gyroscope_for_a_while() {
    let config = GetUpConfig::default();
    let mut watch = StillWatch::default();
    let mut moving = imu(0.0, 1.5);
    moving.gyroscope.y = 1.0;
    watch.update(Duration::ZERO, &moving, &config);
    assert_eq!(watch.still_for(Duration::ZERO), Duration::ZERO);
    watch.update(Duration::from_millis(100), &imu(0.0, 1.5), &config);
    watch.update(Duration::from_millis(700), &imu(0.0, 1.5), &config);
    assert_eq!(
        watch.still_for(Duration::from_millis(700)),
        Duration::from_millis(600)
    );
    watch.update(Duration::from_millis(800), &moving, &config);
    assert_eq!(watch.still_for(Duration::from_millis(800)), Duration::ZERO);
}

/// [`TEST_MOTION`] with its second phase balanced on a torso pitch of 0.2 rad.
const BALANCED_MOTION: &[Keyframe] = &[
    TEST_MOTION[0],
    Keyframe {
        torso_pitch: Some(0.2),
        lying: None,
        ..TEST_MOTION[1]
    },
];

#[test]
fn a_balanced_phase_extends_the_hips_and_presses_the_toes_when_the_torso_leans_past_its_reference() {
    let config = GetUpConfig::default();
    let gains = config.balance;
    let start = Duration::ZERO;
    let mut motion = GetUp::start(LyingSide::Front, BALANCED_MOTION, start, Joints::splat(0.0));
    // The first phase is open loop: whatever the pitch, the targets are the interpolation.
    assert_eq!(
        motion.step(start + Duration::from_millis(500), &imu(0.0, 1.5), &config),
        GetUpStep::Running
    );
    assert!((motion.actuation().position.legs.left.hip_pitch + 0.5).abs() < 1e-5);
    // The first phase ends at a pitch of 0.9, which is where the second phase's reference starts; a
    // quarter through (smoothstep 0.15625) it is 0.9 − 0.7 × 0.15625.
    motion.step(start + Duration::from_millis(1000), &imu(0.0, 0.9), &config);
    let at = start + Duration::from_millis(1125);
    let reference = 0.9 - 0.7 * 0.15625;
    let open_loop_hip = -1.0 + 1.0 * 0.15625;
    let open_loop_ankle = 0.0;
    let leaning = reference + 0.1;
    assert_eq!(motion.step(at, &imu(0.0, leaning), &config), GetUpStep::Running);
    let (hip, ankle) = gains.correction(0.1, 0.0);
    assert!(hip > 0.0 && ankle > 0.0, "{hip} {ankle}");
    let legs = motion.actuation().position.legs;
    for leg in [legs.left, legs.right] {
        assert!(
            (leg.hip_pitch - (open_loop_hip + hip)).abs() < 1e-4,
            "{}",
            leg.hip_pitch
        );
        assert!(
            (leg.ankle_pitch - (open_loop_ankle + ankle)).abs() < 1e-4,
            "{}",
            leg.ankle_pitch
        );
    }
    // Behind the reference and falling back, the other way, no further than the limit.
    let mut falling = imu(0.0, reference - 1.0);
    falling.gyroscope.y = -3.0;
    motion.step(at, &falling, &config);
    let hip = motion.actuation().position.legs.left.hip_pitch;
    assert!((hip - (open_loop_hip - gains.limit)).abs() < 1e-4, "{hip}");
}

#[test]
fn the_balance_correction_is_bounded_and_ignores_bad_readings() {
    let gains = BalanceGains::default();
    let (hip, ankle) = gains.correction(10.0, 0.0);
    assert_eq!((hip, ankle), (gains.limit, gains.limit));
    assert_eq!(gains.correction(f32::NAN, 0.0), (0.0, 0.0));
    assert_eq!(gains.correction(0.0, f32::INFINITY), (0.0, 0.0));
    // The rate term: falling forward at 1 rad/s weighs as `rate` radians of error.
    let (hip, _) = gains.correction(0.0, 1.0);
    assert!((hip - gains.hip * gains.rate).abs() < 1e-6);
}

#[test]
fn a_pose_with_its_own_right_side_mirrors_that_side_and_not_the_left() {
    let left_leg = Leg {
        hip_roll: 0.3,
        hip_pitch: -0.5,
        knee_pitch: 1.0,
        ankle_pitch: -0.2,
        ankle_roll: 0.1,
    };
    let right_leg = Leg {
        hip_roll: -0.2,
        hip_pitch: -1.2,
        knee_pitch: 0.4,
        ankle_pitch: 0.3,
        ankle_roll: 0.05,
    };
    let mut right_arm = nao::poses::STAND_LEFT_ARM;
    right_arm.shoulder_roll = 1.0;
    right_arm.shoulder_pitch = 0.2;
    let pose = KeyPose {
        hip_yaw_pitch: -0.3,
        leg: left_leg,
        arm: nao::poses::STAND_LEFT_ARM,
        head_pitch: 0.0,
        right: Some(SidePose {
            leg: right_leg,
            arm: right_arm,
        }),
    };
    let joints = pose.joints();
    assert_eq!(joints.legs.left, left_leg);
    assert_eq!(joints.left_arm, nao::poses::STAND_LEFT_ARM);
    // The right side's numbers are written as for the left: the rolls are negated on the robot.
    let right = joints.legs.right;
    assert_eq!(
        (right.hip_pitch, right.knee_pitch, right.ankle_pitch),
        (-1.2, 0.4, 0.3)
    );
    assert_eq!((right.hip_roll, right.ankle_roll), (0.2, -0.05));
    assert_eq!(joints.right_arm, nao::poses::mirror_arm(right_arm));
    assert_eq!(joints.right_arm.shoulder_roll, -1.0);
    // Without a right side the pose is symmetric as before.
    let symmetric = KeyPose { right: None, ..pose }.joints();
    assert_eq!(symmetric.legs.right.hip_pitch, -0.5);
    assert_eq!(symmetric.legs.right.hip_roll, -0.3);
}

#[test]
fn the_lying_side_reads_the_same_for_both_ways_of_writing_a_turned_over_attitude() {
    let config = GetUpConfig::default();
    let pi = std::f32::consts::PI;
    // (roll, pitch) and (roll ± π, π − pitch) are one orientation: a fused pitch past a quarter turn
    // after a roll, with the roll wrapped near ±π, still reads the side the chest faces.
    assert_eq!(lying_side(&imu(-2.9, 1.9), &config), Some(LyingSide::Front));
    assert_eq!(lying_side(&imu(0.24, pi - 1.9), &config), Some(LyingSide::Front));
    assert_eq!(lying_side(&imu(3.0, -2.0), &config), Some(LyingSide::Back));
    // Upside down (a head stand) is neither.
    assert_eq!(lying_side(&imu(pi, 0.1), &config), None);
    assert_eq!(lying_side(&imu(-pi, pi - 0.1), &config), None);
}

/// A roll onto the front followed by one phase on the front.
const ROLLING_MOTION: &[Keyframe] = &[
    Keyframe {
        lying: Some(LyingSide::Front),
        max_tilt: None,
        ..TEST_MOTION[0]
    },
    TEST_MOTION[1],
];

#[test]
fn a_lying_checkpoint_stops_a_robot_that_did_not_turn_over_and_passes_one_that_did() {
    let config = GetUpConfig::default();
    let start = Duration::ZERO;
    let end_of_roll = start + Duration::from_millis(1000);
    let mut stuck = GetUp::start(LyingSide::Back, ROLLING_MOTION, start, Joints::splat(0.0));
    assert_eq!(
        stuck.step(start + LIMB_STILL, &imu(0.0, -1.5), &config),
        GetUpStep::Running
    );
    // Still on its back (or only on a side) when the roll ends: stop there.
    for (roll, pitch) in [(0.0, -1.5), (1.5, 0.0)] {
        let mut motion = stuck;
        match motion.step(end_of_roll, &imu(roll, pitch), &config) {
            GetUpStep::Failed(failure) => {
                assert_eq!(failure.phase, "first");
                assert_eq!(failure.expected_side, Some(LyingSide::Front));
                assert!(
                    failure.to_string().contains("did not turn onto its front"),
                    "{failure}"
                );
            }
            other => panic!("expected a failed lying checkpoint, got {other:?}"),
        }
    }
    // On the front, read either way round: the motion goes on, and it now lies on its front.
    for (roll, pitch) in [(0.0, 1.5), (-3.0, std::f32::consts::PI - 1.5)] {
        let mut motion = stuck;
        assert_eq!(
            motion.step(end_of_roll, &imu(roll, pitch), &config),
            GetUpStep::Running
        );
        assert_eq!(motion.phase(), Some("second"));
        assert_eq!(motion.side(), LyingSide::Front);
    }
}

#[test]
fn the_abort_tilt_waits_while_the_robot_turns_over_and_applies_after_the_lying_checkpoint() {
    let config = GetUpConfig::default();
    let start = Duration::ZERO;
    let head_down = imu(0.0, config.abort_tilt + 0.2);
    // Turning over on the ground passes head-down attitudes; only the lying checkpoint judges the roll.
    let mut motion = GetUp::start(LyingSide::Back, ROLLING_MOTION, start, Joints::splat(0.0));
    assert_eq!(
        motion.step(start + LIMB_STILL, &head_down, &config),
        GetUpStep::Running
    );
    assert_eq!(
        motion.step(start + Duration::from_millis(1000), &imu(0.0, 1.5), &config),
        GetUpStep::Running
    );
    assert!(matches!(
        motion.step(start + Duration::from_millis(1100), &head_down, &config),
        GetUpStep::Failed(_)
    ));
}

#[test]
fn the_back_motion_rolls_onto_the_front_checks_it_and_then_runs_the_front_motion() {
    let roll = BACK.len() - FRONT.len();
    assert!(roll > 0);
    assert_eq!(
        &BACK[roll..],
        FRONT,
        "the back motion ends in the whole front motion"
    );
    let check = BACK[roll - 1];
    assert_eq!(check.lying, Some(LyingSide::Front), "{}", check.name);
    assert!(
        BACK[..roll].iter().any(|frame| frame.pose.right.is_some()),
        "a roll needs the two sides to differ"
    );
    assert!(
        FRONT
            .iter()
            .all(|frame| frame.lying.is_none() && frame.pose.right.is_none())
    );
}
