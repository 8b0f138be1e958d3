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
                // from wherever the robot lies, so only the later ones are bounded here.
                if frame.name != motion[0].name {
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
        },
        duration: Duration::from_millis(1000),
        stiffness: PhaseStiffness { legs: 0.7, arms: 0.5 },
        max_tilt: Some(1.0),
        torso_pitch: None,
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
        },
        duration: Duration::from_millis(500),
        stiffness: PhaseStiffness { legs: 1.0, arms: 0.5 },
        max_tilt: Some(0.3),
        torso_pitch: None,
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
