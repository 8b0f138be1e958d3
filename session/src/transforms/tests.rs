use std::collections::HashMap;

use control::gait::kinematics::{self, NAO_LEG};
use nao::Position;
use protocol::{Leg, Side};

use super::*;

fn frame(sequence: u64) -> SensorFrame {
    SensorFrame {
        sequence,
        robot_time_ns: sequence * 12_000_000,
        position: nao::poses::INITIAL,
        ..SensorFrame::default()
    }
}

/// The pose of `frame_id` in `root`, composed from recorded JSON the way a viewer would: parent by parent.
fn compose(message: &serde_json::Value, root: &str, frame_id: &str) -> Pose {
    let mut by_child = HashMap::new();
    for transform in message["transforms"].as_array().unwrap() {
        let t = &transform["translation"];
        let r = &transform["rotation"];
        let number = |value: &serde_json::Value| value.as_f64().unwrap();
        let pose = Pose {
            translation: Position::new(number(&t["x"]), number(&t["y"]), number(&t["z"])),
            rotation: Quaternion {
                w: number(&r["w"]),
                x: number(&r["x"]),
                y: number(&r["y"]),
                z: number(&r["z"]),
            },
        };
        let parent = transform["parent_frame_id"].as_str().unwrap().to_owned();
        by_child.insert(
            transform["child_frame_id"].as_str().unwrap().to_owned(),
            (parent, pose),
        );
    }
    let mut chain = Vec::new();
    let mut current = frame_id.to_owned();
    while current != root {
        let (parent, pose) = by_child
            .get(&current)
            .unwrap_or_else(|| panic!("no transform to {current}"));
        chain.push(*pose);
        current = parent.clone();
    }
    chain
        .iter()
        .rev()
        .fold(Pose::IDENTITY, |pose, child| pose.then(child))
}

#[test]
fn the_recorded_soles_are_where_the_gait_kinematics_put_them() {
    let legs = [
        Leg {
            hip_roll: 0.08,
            hip_pitch: -0.55,
            knee_pitch: 1.1,
            ankle_pitch: -0.5,
            ankle_roll: -0.06,
        },
        Leg {
            hip_roll: -0.12,
            hip_pitch: -0.3,
            knee_pitch: 0.7,
            ankle_pitch: -0.45,
            ankle_roll: 0.1,
        },
    ];
    let mut sample = frame(0);
    sample.position.legs.left = legs[0].map(|angle| angle as f32);
    sample.position.legs.right = legs[1].map(|angle| angle as f32);
    let mut body = BodyFrames::every(1);
    assert!(body.update(&sample, None, logs::FIXED_EPOCH_UNIX_NS));
    let message = serde_json::to_value(body.transforms()).unwrap();
    assert_eq!(message["transforms"].as_array().unwrap().len(), JOINT_COUNT + 1);
    for (side, sole, leg) in [(Side::Left, "l_sole", legs[0]), (Side::Right, "r_sole", legs[1])] {
        // The gait's kinematics in f64 of the f32 angles the frame carries.
        let leg = leg.map(|angle| f64::from(angle as f32));
        let expected = kinematics::forward(&NAO_LEG, side, &leg).position;
        let actual = compose(&message, nao::urdf::ROOT_LINK, sole).translation;
        let error = ((actual.x - expected.x).powi(2)
            + (actual.y - expected.y).powi(2)
            + (actual.z - expected.z).powi(2))
        .sqrt();
        assert!(error < 1e-9, "{sole}: {actual:?} vs {expected:?} ({error} m)");
    }
}

#[test]
fn the_torso_stands_on_its_lower_sole_tilted_as_the_imu_says() {
    let mut sample = frame(0);
    sample.imu.angles.roll = 0.1;
    sample.imu.angles.pitch = -0.05;
    let mut body = BodyFrames::every(1);
    assert!(body.update(&sample, None, logs::FIXED_EPOCH_UNIX_NS));
    let message = serde_json::to_value(body.transforms()).unwrap();
    let left = compose(&message, ODOM_FRAME, "l_sole").translation.z;
    let right = compose(&message, ODOM_FRAME, "r_sole").translation.z;
    assert!(left.min(right).abs() < 1e-12, "soles at {left}, {right}");
    // Rolled left side up: the left sole is the higher one.
    assert!(left > right + 0.005, "soles at {left}, {right}");
    let torso = compose(&message, ODOM_FRAME, nao::urdf::ROOT_LINK);
    let expected = Quaternion::from_roll_pitch_yaw(0.1f32.into(), (-0.05f32).into(), 0.0);
    assert!((torso.rotation.w - expected.w).abs() < 1e-12 && (torso.rotation.x - expected.x).abs() < 1e-12);
}

#[test]
fn yaw_integrates_the_gyroscope_and_every_third_frame_is_recorded() {
    let mut body = BodyFrames::default();
    let mut recorded = 0;
    for sequence in 0..=100 {
        let mut sample = frame(sequence);
        sample.imu.gyroscope.z = 0.5;
        if body.update(&sample, None, logs::FIXED_EPOCH_UNIX_NS) {
            recorded += 1;
        }
    }
    // 100 steps of 12 ms at 0.5 rad/s.
    assert!((body.yaw() - 0.6).abs() < 1e-6, "{}", body.yaw());
    assert_eq!(recorded, 34);
    // A 5 s gap is not integrated.
    let mut late = frame(600);
    late.imu.gyroscope.z = 0.5;
    body.update(&late, None, logs::FIXED_EPOCH_UNIX_NS);
    assert!((body.yaw() - 0.6).abs() < 1e-6, "{}", body.yaw());
}

#[test]
fn joint_states_name_every_joint_and_difference_positions() {
    let mut body = BodyFrames::every(1);
    body.update(&frame(0), None, logs::FIXED_EPOCH_UNIX_NS);
    let mut next = frame(1);
    next.position.legs.left.knee_pitch += 0.012;
    assert!(body.update(&next, None, logs::FIXED_EPOCH_UNIX_NS + 12_000_000));
    let states = serde_json::to_value(body.joint_states()).unwrap();
    let names: Vec<&str> = states["name"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| n.as_str().unwrap())
        .collect();
    assert_eq!(names, JOINT_NAMES.to_vec());
    let knee = names.iter().position(|name| *name == "LKneePitch").unwrap();
    assert_eq!(knee, 10);
    let velocity = states["velocity"][knee].as_f64().unwrap();
    assert!((velocity - 1.0).abs() < 1e-3, "{velocity}");
    assert_eq!(states["effort"], serde_json::json!([]));
    assert_eq!(states["header"]["stamp"]["nsec"], 12_000_000);
}

#[test]
fn the_truth_is_its_own_tree_and_non_finite_frames_are_not_recorded() {
    let mut body = BodyFrames::every(1);
    let truth = sim::GroundTruth {
        time: std::time::Duration::ZERO,
        distance: 0.0,
        segment: 0,
        segment_kind: sim::SegmentKind::Flat,
        slope: 0.0,
        torso_height: 0.3,
        torso: sim::TorsoPose {
            position: [1.0, 0.2, 0.31],
            roll: 0.0,
            pitch: 0.0,
            yaw: std::f64::consts::FRAC_PI_2,
        },
        centre_of_mass: [0.0; 3],
        fallen: false,
        pushes: 0,
        last_push: None,
        feet: sim::FeetTruth::default(),
    };
    assert!(body.update(&frame(0), Some(&truth), logs::FIXED_EPOCH_UNIX_NS));
    let message = serde_json::to_value(body.truth()).unwrap();
    let torso = compose(&message, SIM_WORLD_FRAME, TRUE_TORSO_FRAME);
    assert_eq!(torso.translation, Position::new(1.0, 0.2, 0.31));
    let forward = torso.rotation.rotate(Position::new(1.0, 0.0, 0.0));
    assert!((forward.y - 1.0).abs() < 1e-12, "{forward:?}");
    assert!(body.has_truth());
    let mut broken = frame(1);
    broken.imu.angles.pitch = f32::NAN;
    assert!(!body.update(&broken, None, logs::FIXED_EPOCH_UNIX_NS));
}

#[test]
fn the_schemas_carry_foxglove_and_ros_names() {
    assert_eq!(FrameTransforms::schema_name(), "foxglove.FrameTransforms");
    assert_eq!(JointStatesRecord::schema_name(), "sensor_msgs/JointState");
    assert_eq!(RobotDescription::schema_name(), "std_msgs/String");
    let schema = schemars::schema_for!(FrameTransforms);
    let item = &schema.as_value()["properties"]["transforms"]["items"];
    assert_eq!(item["title"], "foxglove.FrameTransform");
    assert_eq!(item["properties"]["rotation"]["title"], "foxglove.Quaternion");
    assert!(RobotDescription::nao().data.contains("<robot name="));
}
