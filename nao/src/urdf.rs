//! A URDF of the NAO H25 (V5/V6) written from this crate's model, and its kinematic tree as data.
//!
//! [`urdf`] returns the text Foxglove's 3-D panel (and any URDF reader) loads; [`JOINTS`] and [`LINKS`] are the
//! same tree as data, which the session's `foxglove.FrameTransforms` walk, so what a log's transforms move
//! is exactly what the URDF describes. Every movable joint is named as the logs name it
//! ([`protocol::JointId::name`]: `HeadYaw` … `RAnkleRoll`, `LHand`, `RHand`); `RHipYawPitch` is a mimic of
//! `LHipYawPitch`, since the two hips share one motor.
//!
//! Sources (docs/nao.md, "Body"): link lengths, masses, joint limits and the sensor positions are this
//! crate's ([`crate::dimensions`] with the arm's [`NAO_ARM`], [`crate::mass`] with the arm's
//! [`mass::LEFT_ARM_LINKS`], [`crate::joint_limits`]): Aldebaran's published link and mass tables, with
//! centres of mass and inertias from the BSD-licensed `nao_description` URDF. The joints' effort and
//! velocity limits are `nao_description`'s figures (its numbers only). Visuals are simple boxes, cylinders
//! and spheres, sized like the simulator's colliders, not meshes.

mod pose;
mod xml;

use protocol::JointId;

use crate::dimensions::{FOOT_BOX, IMU_POSITION, NAO_ARM, NAO_LEG, NECK_OFFSET_Z, Position, SHOULDER_OFFSET};
use crate::mass::{self, LinkInertia};

pub use pose::{Pose, Quaternion};
pub use xml::urdf;

/// The robot's name in the URDF.
pub const ROBOT_NAME: &str = "NaoH25V6";

/// The root link: the torso frame of [`crate::dimensions`].
pub const ROOT_LINK: &str = "torso";

/// The hand's grip point (the `LHand` joint) in the wrist frame, m.
pub const HAND_OFFSET: Position = Position::new(NAO_ARM.hand_offset_x, 0.0, -NAO_ARM.hand_offset_z);

/// How a joint moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointKind {
    /// Rigid.
    Fixed,
    /// Turns about its axis by the measured position of `joint`, within its limit.
    Revolute(JointId),
    /// Turns by the position of another joint (`RHipYawPitch` follows `LHipYawPitch`).
    Mimic(JointId),
}

/// One joint of the tree: at `origin` in the `parent` link's frame (no rotation at zero angle), turning
/// the `child` link about `axis`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joint {
    /// The URDF name: the logs' joint name for a movable joint.
    pub name: &'static str,
    /// How it moves.
    pub kind: JointKind,
    /// Parent link.
    pub parent: &'static str,
    /// Child link.
    pub child: &'static str,
    /// Child frame origin in the parent frame, m.
    pub origin: Position,
    /// Unit axis in the parent (and child) frame.
    pub axis: Position,
    /// Effort limit, N·m (`nao_description`); 0 for fixed joints.
    pub effort: f64,
    /// Velocity limit, rad/s (Aldebaran's motor tables, via `nao_description`); 0 for fixed joints.
    pub velocity: f64,
}

impl Joint {
    /// The joint whose position drives this one, if it moves.
    pub fn driver(&self) -> Option<JointId> {
        match self.kind {
            JointKind::Fixed => None,
            JointKind::Revolute(joint) | JointKind::Mimic(joint) => Some(joint),
        }
    }

    /// The child frame in the parent frame with the driving joint at `angle` (ignored if fixed).
    pub fn pose(&self, angle: f64) -> Pose {
        Pose {
            translation: self.origin,
            rotation: match self.kind {
                JointKind::Fixed => Quaternion::IDENTITY,
                _ => Quaternion::about(self.axis, angle),
            },
        }
    }
}

/// A visual shape, in its link's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A box of these full side lengths along x, y, z, m.
    Box(Position),
    /// A cylinder along z, m.
    Cylinder {
        /// Radius.
        radius: f64,
        /// Length.
        length: f64,
    },
    /// A sphere, m.
    Sphere {
        /// Radius.
        radius: f64,
    },
}

/// A link's look: a shape centred at `origin` in the link frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Visual {
    /// The shape.
    pub shape: Shape,
    /// Its centre in the link frame, m.
    pub origin: Position,
}

/// One link: its mass properties and its look, either of which may be absent (a frame only).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// The frame's name, as in the transforms.
    pub name: &'static str,
    /// Mass, centre of mass and inertia, in the link frame.
    pub inertial: Option<LinkInertia>,
    /// What Foxglove draws.
    pub visual: Option<Visual>,
}

const X: Position = Position::new(1.0, 0.0, 0.0);
const Y: Position = Position::new(0.0, 1.0, 0.0);
const Z: Position = Position::new(0.0, 0.0, 1.0);
const ORIGIN: Position = Position::new(0.0, 0.0, 0.0);
const HALF: f64 = std::f64::consts::FRAC_1_SQRT_2;

const fn revolute(
    joint: JointId,
    parent: &'static str,
    child: &'static str,
    origin: Position,
    axis: Position,
    effort: f64,
    velocity: f64,
) -> Joint {
    Joint {
        name: joint_name(joint),
        kind: JointKind::Revolute(joint),
        parent,
        child,
        origin,
        axis,
        effort,
        velocity,
    }
}

const fn fixed(name: &'static str, parent: &'static str, child: &'static str, origin: Position) -> Joint {
    Joint {
        name,
        kind: JointKind::Fixed,
        parent,
        child,
        origin,
        axis: X,
        effort: 0.0,
        velocity: 0.0,
    }
}

const fn joint_name(joint: JointId) -> &'static str {
    protocol::joints::JOINT_NAMES[joint as usize]
}

// Effort (N·m) and velocity (rad/s) limits by motor, from nao_description.
const HEAD_YAW_LIMITS: (f64, f64) = (1.547, 8.26797);
const HEAD_PITCH_LIMITS: (f64, f64) = (1.532, 7.19407);
const SHOULDER_PITCH_LIMITS: (f64, f64) = (1.329, 8.26797);
const SHOULDER_ROLL_LIMITS: (f64, f64) = (1.7835, 7.19407);
const ELBOW_YAW_LIMITS: (f64, f64) = (1.547, 8.26797);
const ELBOW_ROLL_LIMITS: (f64, f64) = (1.532, 7.19407);
const WRIST_YAW_LIMITS: (f64, f64) = (0.4075, 24.6229);
const HAND_LIMITS: (f64, f64) = (0.292, 8.33);
const HIP_ROLL_LIMITS: (f64, f64) = (3.348, 4.16174);
const PITCH_LIMITS: (f64, f64) = (3.023, 6.40239);

/// The joints of one arm, shoulder to gripper. `sign` is 1 for the left arm, −1 for the right.
const fn arm(ids: [JointId; 6], links: [&'static str; 6], sign: f64) -> [Joint; 6] {
    let [pitch, roll, elbow_yaw, elbow_roll, wrist, hand] = ids;
    let [shoulder, bicep, elbow, forearm, wrist_link, gripper] = links;
    let shoulder_origin = Position::new(SHOULDER_OFFSET.x, sign * SHOULDER_OFFSET.y, SHOULDER_OFFSET.z);
    [
        revolute(
            pitch,
            ROOT_LINK,
            shoulder,
            shoulder_origin,
            Y,
            SHOULDER_PITCH_LIMITS.0,
            SHOULDER_PITCH_LIMITS.1,
        ),
        revolute(
            roll,
            shoulder,
            bicep,
            ORIGIN,
            Z,
            SHOULDER_ROLL_LIMITS.0,
            SHOULDER_ROLL_LIMITS.1,
        ),
        revolute(
            elbow_yaw,
            bicep,
            elbow,
            Position::new(NAO_ARM.upper_arm, sign * NAO_ARM.elbow_offset_y, 0.0),
            X,
            ELBOW_YAW_LIMITS.0,
            ELBOW_YAW_LIMITS.1,
        ),
        revolute(
            elbow_roll,
            elbow,
            forearm,
            ORIGIN,
            Z,
            ELBOW_ROLL_LIMITS.0,
            ELBOW_ROLL_LIMITS.1,
        ),
        revolute(
            wrist,
            forearm,
            wrist_link,
            Position::new(NAO_ARM.lower_arm, 0.0, 0.0),
            X,
            WRIST_YAW_LIMITS.0,
            WRIST_YAW_LIMITS.1,
        ),
        revolute(
            hand,
            wrist_link,
            gripper,
            HAND_OFFSET,
            X,
            HAND_LIMITS.0,
            HAND_LIMITS.1,
        ),
    ]
}

/// The joints of one leg, pelvis to foot, then the sole. `sign` is 1 for the left leg, −1 for the right.
const fn leg(ids: [JointId; 5], hip_yaw_pitch: JointKind, links: [&'static str; 7], sign: f64) -> [Joint; 7] {
    let [hip_roll, hip_pitch, knee, ankle_pitch, ankle_roll] = ids;
    let [pelvis, hip, thigh, tibia, ankle, foot, sole] = links;
    let [name, sole_name] = if sign > 0.0 {
        ["LHipYawPitch", "LSole"]
    } else {
        ["RHipYawPitch", "RSole"]
    };
    let hip_origin = Position::new(0.0, sign * NAO_LEG.hip_offset_y, -NAO_LEG.hip_offset_z);
    [
        Joint {
            name,
            kind: hip_yaw_pitch,
            parent: ROOT_LINK,
            child: pelvis,
            origin: hip_origin,
            // 45° between y and z; the right leg's axis mirrors the left's (as in the simulator).
            axis: Position::new(0.0, HALF, -sign * HALF),
            effort: HIP_ROLL_LIMITS.0,
            velocity: HIP_ROLL_LIMITS.1,
        },
        revolute(
            hip_roll,
            pelvis,
            hip,
            ORIGIN,
            X,
            HIP_ROLL_LIMITS.0,
            HIP_ROLL_LIMITS.1,
        ),
        revolute(hip_pitch, hip, thigh, ORIGIN, Y, PITCH_LIMITS.0, PITCH_LIMITS.1),
        revolute(
            knee,
            thigh,
            tibia,
            Position::new(0.0, 0.0, -NAO_LEG.thigh),
            Y,
            PITCH_LIMITS.0,
            PITCH_LIMITS.1,
        ),
        revolute(
            ankle_pitch,
            tibia,
            ankle,
            Position::new(0.0, 0.0, -NAO_LEG.tibia),
            Y,
            PITCH_LIMITS.0,
            PITCH_LIMITS.1,
        ),
        revolute(
            ankle_roll,
            ankle,
            foot,
            ORIGIN,
            X,
            HIP_ROLL_LIMITS.0,
            HIP_ROLL_LIMITS.1,
        ),
        fixed(
            sole_name,
            foot,
            sole,
            Position::new(0.0, 0.0, -NAO_LEG.foot_height),
        ),
    ]
}

const LEFT_ARM: [Joint; 6] = arm(
    [
        JointId::LShoulderPitch,
        JointId::LShoulderRoll,
        JointId::LElbowYaw,
        JointId::LElbowRoll,
        JointId::LWristYaw,
        JointId::LHand,
    ],
    [
        "l_shoulder",
        "l_bicep",
        "l_elbow",
        "l_forearm",
        "l_wrist",
        "l_gripper",
    ],
    1.0,
);

const RIGHT_ARM: [Joint; 6] = arm(
    [
        JointId::RShoulderPitch,
        JointId::RShoulderRoll,
        JointId::RElbowYaw,
        JointId::RElbowRoll,
        JointId::RWristYaw,
        JointId::RHand,
    ],
    [
        "r_shoulder",
        "r_bicep",
        "r_elbow",
        "r_forearm",
        "r_wrist",
        "r_gripper",
    ],
    -1.0,
);

const LEFT_LEG: [Joint; 7] = leg(
    [
        JointId::LHipRoll,
        JointId::LHipPitch,
        JointId::LKneePitch,
        JointId::LAnklePitch,
        JointId::LAnkleRoll,
    ],
    JointKind::Revolute(JointId::LHipYawPitch),
    [
        "l_pelvis", "l_hip", "l_thigh", "l_tibia", "l_ankle", "l_foot", "l_sole",
    ],
    1.0,
);

const RIGHT_LEG: [Joint; 7] = leg(
    [
        JointId::RHipRoll,
        JointId::RHipPitch,
        JointId::RKneePitch,
        JointId::RAnklePitch,
        JointId::RAnkleRoll,
    ],
    JointKind::Mimic(JointId::LHipYawPitch),
    [
        "r_pelvis", "r_hip", "r_thigh", "r_tibia", "r_ankle", "r_foot", "r_sole",
    ],
    -1.0,
);

/// Number of joints in the tree (movable, mimic and fixed).
pub const JOINT_COUNT: usize = 2 + 2 * 6 + 2 * 7 + 1;

/// Every joint, each after the joint that moves its parent (so one pass composes the whole tree).
pub const JOINTS: [Joint; JOINT_COUNT] = {
    let mut all = [fixed("", ROOT_LINK, ROOT_LINK, ORIGIN); JOINT_COUNT];
    let neck = Position::new(0.0, 0.0, NECK_OFFSET_Z);
    all[0] = revolute(
        JointId::HeadYaw,
        ROOT_LINK,
        "neck",
        neck,
        Z,
        HEAD_YAW_LIMITS.0,
        HEAD_YAW_LIMITS.1,
    );
    all[1] = revolute(
        JointId::HeadPitch,
        "neck",
        "head",
        ORIGIN,
        Y,
        HEAD_PITCH_LIMITS.0,
        HEAD_PITCH_LIMITS.1,
    );
    let mut index = 2;
    let mut i = 0;
    while i < 6 {
        all[index] = LEFT_ARM[i];
        all[index + 6] = RIGHT_ARM[i];
        index += 1;
        i += 1;
    }
    index += 6;
    i = 0;
    while i < 7 {
        all[index] = LEFT_LEG[i];
        all[index + 7] = RIGHT_LEG[i];
        index += 1;
        i += 1;
    }
    index += 7;
    all[index] = fixed("IMU", ROOT_LINK, "imu", IMU_POSITION);
    all
};

const fn frame(name: &'static str) -> Link {
    Link {
        name,
        inertial: None,
        visual: None,
    }
}

const fn body(name: &'static str, inertial: Option<LinkInertia>, shape: Shape, origin: Position) -> Link {
    Link {
        name,
        inertial,
        visual: Some(Visual { shape, origin }),
    }
}

const fn mirror(link: Link, name: &'static str) -> Link {
    Link {
        name,
        inertial: match link.inertial {
            Some(inertial) => Some(inertial.mirrored()),
            None => None,
        },
        visual: match link.visual {
            Some(visual) => Some(Visual {
                shape: visual.shape,
                origin: visual.origin.mirrored(),
            }),
            None => None,
        },
    }
}

const LIMB: f64 = 0.04;

const LEFT_LINKS: [Link; 13] = [
    body(
        "l_shoulder",
        Some(mass::LEFT_ARM_LINKS.shoulder),
        Shape::Sphere { radius: 0.025 },
        ORIGIN,
    ),
    body(
        "l_bicep",
        Some(mass::LEFT_ARM_LINKS.bicep),
        Shape::Box(Position::new(0.09, LIMB, LIMB)),
        Position::new(0.05, 0.0, 0.0),
    ),
    Link {
        name: "l_elbow",
        inertial: Some(mass::LEFT_ARM_LINKS.elbow),
        visual: None,
    },
    body(
        "l_forearm",
        Some(mass::LEFT_ARM_LINKS.forearm),
        Shape::Box(Position::new(0.05, LIMB, LIMB)),
        Position::new(0.028, 0.0, 0.0),
    ),
    body(
        "l_wrist",
        Some(mass::LEFT_ARM_LINKS.hand),
        Shape::Box(Position::new(0.07, 0.035, LIMB)),
        Position::new(0.04, 0.0, -0.005),
    ),
    frame("l_gripper"),
    Link {
        name: "l_pelvis",
        inertial: Some(mass::LEFT_LEG.pelvis),
        visual: None,
    },
    body(
        "l_hip",
        Some(mass::LEFT_LEG.hip),
        Shape::Sphere { radius: 0.025 },
        ORIGIN,
    ),
    body(
        "l_thigh",
        Some(mass::LEFT_LEG.thigh),
        Shape::Cylinder {
            radius: 0.025,
            length: 0.11,
        },
        Position::new(0.0, 0.0, -0.05),
    ),
    body(
        "l_tibia",
        Some(mass::LEFT_LEG.tibia),
        Shape::Cylinder {
            radius: 0.022,
            length: 0.104,
        },
        Position::new(0.0, 0.0, -0.05),
    ),
    body(
        "l_ankle",
        Some(mass::LEFT_LEG.ankle),
        Shape::Sphere { radius: 0.02 },
        ORIGIN,
    ),
    body(
        "l_foot",
        Some(mass::LEFT_LEG.foot),
        Shape::Box(Position::new(
            2.0 * FOOT_BOX.half_length,
            2.0 * FOOT_BOX.half_width,
            2.0 * FOOT_BOX.half_thickness,
        )),
        Position::new(
            FOOT_BOX.forward_offset,
            0.0,
            FOOT_BOX.half_thickness - NAO_LEG.foot_height,
        ),
    ),
    frame("l_sole"),
];

/// Number of links in the tree.
pub const LINK_COUNT: usize = 1 + 2 + 2 * 13 + 1;

/// Every link: the torso, head, arms, legs and the IMU frame.
pub const LINKS: [Link; LINK_COUNT] = {
    let torso = body(
        ROOT_LINK,
        Some(mass::TORSO),
        Shape::Box(Position::new(0.09, 0.11, 0.17)),
        Position::new(-0.005, 0.0, 0.02),
    );
    let mut all = [torso; LINK_COUNT];
    all[1] = body(
        "neck",
        Some(mass::NECK),
        Shape::Cylinder {
            radius: 0.015,
            length: 0.04,
        },
        Position::new(0.0, 0.0, -0.02),
    );
    all[2] = body(
        "head",
        Some(mass::HEAD),
        Shape::Sphere { radius: 0.065 },
        Position::new(0.0, 0.0, 0.05),
    );
    let right = [
        "r_shoulder",
        "r_bicep",
        "r_elbow",
        "r_forearm",
        "r_wrist",
        "r_gripper",
        "r_pelvis",
        "r_hip",
        "r_thigh",
        "r_tibia",
        "r_ankle",
        "r_foot",
        "r_sole",
    ];
    let mut i = 0;
    while i < 13 {
        all[3 + i] = LEFT_LINKS[i];
        all[16 + i] = mirror(LEFT_LINKS[i], right[i]);
        i += 1;
    }
    all[29] = frame("imu");
    all
};

/// The link named `name`.
pub fn link(name: &str) -> Option<&'static Link> {
    LINKS.iter().find(|link| link.name == name)
}

/// The pose of every link in the torso frame for the measured `angles` (rad; hands as their 0..1 open
/// fraction), in [`JOINTS`] order (each joint's child); the torso itself is the identity.
pub fn link_poses(angles: &protocol::Joints<f32>) -> [(&'static str, Pose); JOINT_COUNT] {
    let values = angles.to_lola_array();
    let mut poses = [(ROOT_LINK, Pose::IDENTITY); JOINT_COUNT];
    for (index, joint) in JOINTS.iter().enumerate() {
        let parent = poses[..index]
            .iter()
            .find(|(name, _)| *name == joint.parent)
            .map_or(Pose::IDENTITY, |(_, pose)| *pose);
        let angle = joint
            .driver()
            .map_or(0.0, |id| f64::from(values[id.lola_index()]));
        poses[index] = (joint.child, parent.then(&joint.pose(angle)));
    }
    poses
}

#[cfg(test)]
mod tests;
