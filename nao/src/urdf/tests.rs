use std::collections::BTreeSet;

use protocol::Joints;
use protocol::joints::JOINT_NAMES;

use super::*;
use crate::dimensions::NAO_ARM;
use crate::mass::total_mass;

#[test]
fn the_movable_joints_are_the_logs_joints_each_once_and_rhipyawpitch_follows_lhipyawpitch() {
    let movable: Vec<&str> = JOINTS
        .iter()
        .filter(|joint| matches!(joint.kind, JointKind::Revolute(_)))
        .map(|joint| joint.name)
        .collect();
    let unique: BTreeSet<&str> = movable.iter().copied().collect();
    assert_eq!(movable.len(), unique.len(), "{movable:?}");
    assert_eq!(unique, JOINT_NAMES.iter().copied().collect::<BTreeSet<_>>());
    let mimics: Vec<(&str, JointKind)> = JOINTS
        .iter()
        .filter(|joint| matches!(joint.kind, JointKind::Mimic(_)))
        .map(|joint| (joint.name, joint.kind))
        .collect();
    assert_eq!(
        mimics,
        vec![("RHipYawPitch", JointKind::Mimic(JointId::LHipYawPitch))]
    );
    for joint in &JOINTS {
        if let JointKind::Revolute(id) = joint.kind {
            assert_eq!(joint.name, id.name());
        }
    }
}

#[test]
fn the_joints_form_one_tree_over_the_links_in_composition_order() {
    let mut seen = BTreeSet::from([ROOT_LINK]);
    for joint in &JOINTS {
        assert!(
            seen.contains(joint.parent),
            "{} comes before its parent {}",
            joint.name,
            joint.parent
        );
        assert!(
            seen.insert(joint.child),
            "{} is the child of two joints",
            joint.child
        );
        assert!(link(joint.child).is_some(), "{} has no link", joint.child);
        let norm = (joint.axis.x.powi(2) + joint.axis.y.powi(2) + joint.axis.z.powi(2)).sqrt();
        assert!((norm - 1.0).abs() < 1e-12, "{} axis {norm}", joint.name);
    }
    let links: BTreeSet<&str> = LINKS.iter().map(|link| link.name).collect();
    assert_eq!(links.len(), LINK_COUNT);
    assert_eq!(seen, links);
}

#[test]
fn the_urdf_weighs_what_the_model_weighs() {
    let urdf_mass: f64 = LINKS
        .iter()
        .filter_map(|link| link.inertial)
        .map(|inertial| inertial.mass)
        .sum();
    assert!(
        (urdf_mass - total_mass()).abs() < 1e-12,
        "{urdf_mass} vs {}",
        total_mass()
    );
    assert!((urdf_mass - 5.30).abs() < 0.01, "{urdf_mass}");
}

#[test]
fn at_zero_angles_the_soles_hang_straight_below_the_hips() {
    let poses = link_poses(&Joints::splat(0.0));
    let sole = |name: &str| {
        poses
            .iter()
            .find(|(link, _)| *link == name)
            .map(|(_, pose)| pose.translation)
    };
    let down = NAO_LEG.hip_offset_z + NAO_LEG.thigh + NAO_LEG.tibia + NAO_LEG.foot_height;
    assert_eq!(sole("l_sole"), Some(Position::new(0.0, 0.05, -down)));
    assert_eq!(sole("r_sole"), Some(Position::new(0.0, -0.05, -down)));
    // Shoulder pitch of +90° points the arm down: the grip point ends below the shoulder.
    let mut arms_down = Joints::splat(0.0);
    arms_down.left_arm.shoulder_pitch = std::f32::consts::FRAC_PI_2;
    let gripper = link_poses(&arms_down)
        .iter()
        .find(|(link, _)| *link == "l_gripper")
        .map(|(_, pose)| pose.translation);
    let reach = NAO_ARM.upper_arm + NAO_ARM.lower_arm + HAND_OFFSET.x;
    let gripper = gripper.unwrap();
    assert!(
        (gripper.z - (SHOULDER_OFFSET.z - reach)).abs() < 1e-6,
        "{gripper:?}"
    );
}

#[test]
fn the_urdf_text_names_every_link_and_joint_with_limits() {
    let text = urdf();
    for link in &LINKS {
        assert!(
            text.contains(&format!(r#"<link name="{}""#, link.name)),
            "{}",
            link.name
        );
    }
    for joint in &JOINTS {
        assert!(
            text.contains(&format!(r#"<joint name="{}" "#, joint.name)),
            "{}",
            joint.name
        );
    }
    assert_eq!(text.matches("<limit ").count(), JOINT_NAMES.len() + 1);
    assert!(text.contains(r#"<mimic joint="LHipYawPitch""#));
}
