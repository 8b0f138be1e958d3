use protocol::{JointId, Joints, Leg};

use crate::dimensions::NAO_ARM;
use crate::dimensions::{
    FOOT_BOX, FSR_POSITIONS, HIP_TO_NECK_Z, IMU_POSITION, NECK_OFFSET_Z, SHOULDER_OFFSET,
};
use crate::joint_limits::JOINT_LIMITS;
use crate::mass::{self, HEAD, LEFT_ARM, LEFT_ARM_LINKS, LEFT_LEG, LinkInertia, NECK, TORSO};
use crate::poses::{self, INITIAL, SIT, WALK_SIT_LEG};
use crate::{NAO_LEG, Position};

fn assert_within_limits(name: &str, pose: &Joints<f32>) {
    for joint in JointId::ALL {
        let (range, value) = (JOINT_LIMITS.get(joint), pose.get(joint));
        assert!(
            range.contains(value),
            "{name}: {} = {value} outside {}..{}",
            joint.name(),
            range.min,
            range.max
        );
    }
}

#[test]
fn every_pose_lies_within_the_joint_limits() {
    assert_within_limits("initial", &INITIAL);
    assert_within_limits("sit", &SIT);
    // The executor's legs come from the walk engine; its arms must fit with any legal legs.
    assert_within_limits("stand", &poses::stand(INITIAL.legs));
    for side in [protocol::Side::Left, protocol::Side::Right] {
        let limits = JOINT_LIMITS.legs.side(side).to_array();
        for (range, value) in limits.iter().zip(WALK_SIT_LEG.to_array()) {
            assert!(
                (f64::from(range.min)..=f64::from(range.max)).contains(&value),
                "walk sit {side:?}: {value} outside {range:?}"
            );
        }
    }
}

#[test]
fn the_initial_pose_keeps_the_soles_flat_and_the_arms_mirror() {
    let leg: Leg<f32> = INITIAL.legs.left;
    assert_eq!(leg.hip_pitch + leg.knee_pitch + leg.ankle_pitch, 0.0);
    assert_eq!(INITIAL.legs.left, INITIAL.legs.right);
    assert_eq!(poses::mirror_arm(INITIAL.right_arm), INITIAL.left_arm);
    assert_eq!(SIT.right_arm.elbow_roll, -SIT.left_arm.elbow_roll);
    let walk_sit = WALK_SIT_LEG.hip_pitch + WALK_SIT_LEG.knee_pitch + WALK_SIT_LEG.ankle_pitch;
    assert!(walk_sit.abs() < 1e-12, "walk sit pitch sum {walk_sit}");
}

#[test]
fn dimensions_are_positive_and_finite() {
    let lengths = [
        ("hip_offset_y", NAO_LEG.hip_offset_y),
        ("hip_offset_z", NAO_LEG.hip_offset_z),
        ("thigh", NAO_LEG.thigh),
        ("tibia", NAO_LEG.tibia),
        ("foot_height", NAO_LEG.foot_height),
        ("neck_offset_z", NECK_OFFSET_Z),
        ("hip_to_neck_z", HIP_TO_NECK_Z),
        ("shoulder_offset_y", SHOULDER_OFFSET.y),
        ("shoulder_offset_z", SHOULDER_OFFSET.z),
        ("foot half_length", FOOT_BOX.half_length),
        ("foot half_width", FOOT_BOX.half_width),
        ("foot half_thickness", FOOT_BOX.half_thickness),
    ];
    for (name, value) in lengths {
        assert!(value.is_finite() && value > 0.0, "{name} = {value}");
    }
    let position = |p: Position| [p.x, p.y, p.z];
    assert!(position(IMU_POSITION).iter().all(|value| value.is_finite()));
    // The foot box's bottom is the sole, so it must fit below the ankle.
    const { assert!(2.0 * FOOT_BOX.half_thickness < NAO_LEG.foot_height) };
}

#[test]
fn the_fsrs_lie_on_the_sole() {
    for sensor in FSR_POSITIONS.to_array() {
        let forward = sensor.x - FOOT_BOX.forward_offset;
        assert!(forward.abs() < FOOT_BOX.half_length, "{sensor:?}");
        assert!(sensor.y.abs() < FOOT_BOX.half_width, "{sensor:?}");
    }
}

#[test]
fn masses_and_inertias_are_physical_and_sum_to_the_documented_robot() {
    let links: Vec<LinkInertia> = [TORSO, NECK, HEAD, LEFT_ARM]
        .into_iter()
        .chain(LEFT_LEG.to_array())
        .chain(LEFT_ARM_LINKS.to_array())
        .collect();
    for link in links {
        let i = link.inertia;
        assert!(link.mass.is_finite() && link.mass > 0.0, "{link:?}");
        assert!(i.ixx > 0.0 && i.iyy > 0.0 && i.izz > 0.0, "{link:?}");
        // A body's principal moments obey the triangle inequality; the products are small here.
        assert!(
            i.ixx + i.iyy >= i.izz && i.iyy + i.izz >= i.ixx && i.izz + i.ixx >= i.iyy,
            "{link:?}"
        );
    }
    let total = mass::total_mass();
    assert!((total - 5.3).abs() < 0.05, "total mass {total}");
}

#[test]
fn mirroring_flips_only_lateral_terms() {
    let left = LEFT_LEG.thigh;
    let right = left.mirrored();
    assert_eq!(right.centre_of_mass.y, -left.centre_of_mass.y);
    assert_eq!(right.centre_of_mass.x, left.centre_of_mass.x);
    assert_eq!(right.inertia.ixy, -left.inertia.ixy);
    assert_eq!(right.inertia.iyz, -left.inertia.iyz);
    assert_eq!(right.inertia.ixz, left.inertia.ixz);
    assert_eq!(right.mirrored(), left);
}

#[test]
fn the_arm_links_sum_to_the_lumped_arm_and_have_the_documented_lengths() {
    let links: f64 = LEFT_ARM_LINKS.to_array().iter().map(|link| link.mass).sum();
    assert!(
        (links - LEFT_ARM.mass).abs() < 1e-9,
        "arm links {links} kg, lump {} kg",
        LEFT_ARM.mass
    );
    assert!((links - 0.57858).abs() < 1e-9, "arm links {links} kg");
    let right = LEFT_ARM_LINKS.mirrored();
    assert_eq!(
        right.bicep.centre_of_mass.y,
        -LEFT_ARM_LINKS.bicep.centre_of_mass.y
    );
    assert_eq!(right.mirrored(), LEFT_ARM_LINKS);
    // Shoulder to hand centre, arm stretched: 105 + 55.95 + 57.75 mm.
    let reach = NAO_ARM.upper_arm + NAO_ARM.lower_arm + NAO_ARM.hand_offset_x;
    assert!((reach - 0.2187).abs() < 1e-9, "reach {reach} m");
    const { assert!(NAO_ARM.elbow_offset_y > 0.0 && NAO_ARM.hand_offset_z > 0.0) };
}
