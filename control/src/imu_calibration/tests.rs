use super::*;
use crate::gait::kinematics::{FootPose, NAO_LEG, inverse};
use protocol::Leg;

/// A robot standing still on a level floor with its torso pitched by `pitch`, and an IMU whose
/// accelerometer reads `bias` more and whose angles read `angle_bias` more than a level board would.
fn standing(pitch: f64, bias: [f32; 3], angle_bias: [f32; 2]) -> SensorFrame {
    let mut frame = SensorFrame::default();
    frame.agent.program = ProgramKind::Stand;
    frame.robot_time_ns = SETTLE_NS;
    for side in [Side::Left, Side::Right] {
        let y = if side == Side::Left { 0.05 } else { -0.05 };
        // Level soles under a torso pitched forward by `pitch` are pitched by −pitch in its frame.
        let pose = FootPose {
            position: Vec3::new(0.02, y, -0.31),
            pitch: -pitch,
            roll: 0.0,
            yaw: 0.0,
        };
        let leg = inverse(&NAO_LEG, side, &pose).unwrap();
        *frame.position.legs.side_mut(side) = Leg::from_array(leg.to_array().map(|v| v as f32));
    }
    frame.fsr.left.front_left = 1.2;
    frame.fsr.right.rear_right = 1.2;
    // LoLA reads −g along up; up in a forward-pitched torso is (−sin p, 0, cos p).
    let (sin, cos) = pitch.sin_cos();
    frame.imu.accelerometer = Vector3::new(
        (GRAVITY * sin) as f32 + bias[0],
        bias[1],
        (-GRAVITY * cos) as f32 + bias[2],
    );
    frame.imu.angles = TorsoAngles {
        roll: angle_bias[0],
        pitch: pitch as f32 + angle_bias[1],
    };
    frame
}

/// A measurement whose stand began at robot time 0, so frames at [`SETTLE_NS`] count.
fn settled() -> ImuCalibrationMeasurement {
    let mut measurement = ImuCalibrationMeasurement::new();
    let mut first = standing(0.0, [0.0; 3], [0.0; 2]);
    first.robot_time_ns = 0;
    assert!(!measurement.add(&first));
    measurement
}

#[test]
fn the_offsets_are_what_the_imu_reads_beyond_the_level_soles() {
    let bias = [0.15, -0.12, 0.08];
    let angle_bias = [-0.012, 0.015];
    let mut measurement = settled();
    for _ in 0..MIN_FRAMES {
        assert!(measurement.add(&standing(0.06, bias, angle_bias)));
    }
    let calibration = measurement.finish().unwrap();
    let a = calibration.accelerometer_offset;
    for (got, want) in [a.x, a.y, a.z].into_iter().zip(bias) {
        assert!((got - want).abs() < 1e-4, "{a:?} against {bias:?}");
    }
    assert!((calibration.angle_offset.roll - angle_bias[0]).abs() < 1e-5);
    assert!((calibration.angle_offset.pitch - angle_bias[1]).abs() < 1e-5);
    assert_eq!(calibration.frames, MIN_FRAMES);
    // Corrected, the board reads as level as the soles say.
    let corrected = calibration.correct(&standing(0.06, bias, angle_bias).imu);
    assert!((corrected.angles.pitch - 0.06).abs() < 1e-5);
    assert!(corrected.accelerometer.y.abs() < 1e-4);
}

#[test]
fn moving_or_lifted_frames_are_left_out_and_too_few_are_refused() {
    let mut measurement = ImuCalibrationMeasurement::new();
    // The first frame of the stand starts its settling clock.
    let mut first = standing(0.0, [0.0; 3], [0.0; 2]);
    first.robot_time_ns = 0;
    assert!(!measurement.add(&first));
    let mut turning = standing(0.0, [0.0; 3], [0.0; 2]);
    turning.imu.gyroscope.y = 0.5;
    assert!(!measurement.add(&turning));
    let mut lifted = standing(0.0, [0.0; 3], [0.0; 2]);
    lifted.fsr.right = Default::default();
    assert!(!measurement.add(&lifted));
    let mut broken = standing(0.0, [0.0; 3], [0.0; 2]);
    broken.position.legs.left.knee_pitch = f32::NAN;
    assert!(!measurement.add(&broken));
    assert!(measurement.add(&standing(0.0, [0.0; 3], [0.0; 2])));
    // A new stand (after a walk) settles again before its frames count.
    let mut walking = standing(0.0, [0.0; 3], [0.0; 2]);
    walking.agent.program = ProgramKind::Gait;
    assert!(!measurement.add(&walking));
    let mut standing_again = standing(0.0, [0.0; 3], [0.0; 2]);
    standing_again.robot_time_ns = 2 * SETTLE_NS;
    assert!(!measurement.add(&standing_again));
    standing_again.robot_time_ns = 3 * SETTLE_NS;
    assert!(measurement.add(&standing_again));
    let message = measurement.finish().unwrap_err().to_string();
    assert!(message.contains("only 2 of 8 frames"), "{message}");
    assert!(
        message.contains("3 not in the stand pose or not yet settled"),
        "{message}"
    );
    assert!(
        message.contains("1 turning")
            && message.contains("1 with a foot")
            && message.contains("1 not finite")
    );
}

#[test]
fn a_robot_on_a_slope_is_refused_by_the_range_check() {
    let mut measurement = settled();
    for _ in 0..MIN_FRAMES {
        // The board says the torso is tilted 0.2 rad more than the soles allow on a level floor.
        measurement.add(&standing(0.0, [0.0; 3], [0.0, 0.2]));
    }
    let message = measurement.finish().unwrap_err().to_string();
    assert!(message.contains("angle_offset.pitch"), "{message}");
    let bad = ImuCalibration {
        accelerometer_offset: Vector3::new(f32::NAN, 0.0, 0.0),
        ..ImuCalibration::default()
    };
    assert!(
        bad.validate()
            .unwrap_err()
            .to_string()
            .contains("accelerometer_offset.x")
    );
}
