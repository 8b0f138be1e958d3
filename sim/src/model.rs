//! The NAO body of the [`nao`] crate in the simulator's terms: `f32` rapier vectors, links in the frames the
//! multibody uses, right-side links mirrored once here.
//!
//! No figure is defined here; each comes from `nao` and narrows to the `f32` its decimal has (the sums
//! below are done in `f32`, in the order the simulator has always used, so the body is bit-for-bit the one
//! it was). Frames follow the NAO: x forward, y left, z up, origin at the torso frame.

use nao::dimensions::{self, FOOT_BOX, SolePoint};
use nao::{NAO_ARM, NAO_LEG, Position, mass};
use rapier3d::math::Vector as Vec3;

/// Hip joints' lateral offset from the torso frame, m.
pub const HIP_OFFSET_Y: f32 = NAO_LEG.hip_offset_y as f32;
/// Hip joints' drop below the torso frame, m.
pub const HIP_OFFSET_Z: f32 = NAO_LEG.hip_offset_z as f32;
/// Hip to knee, m.
pub const THIGH_LENGTH: f32 = NAO_LEG.thigh as f32;
/// Knee to ankle, m.
pub const TIBIA_LENGTH: f32 = NAO_LEG.tibia as f32;
/// Ankle to sole, m.
pub const FOOT_HEIGHT: f32 = NAO_LEG.foot_height as f32;
/// Neck joint above the torso frame, m.
pub const NECK_OFFSET_Z: f32 = dimensions::NECK_OFFSET_Z as f32;
/// The inertial unit in the torso frame, m.
pub const IMU_POSITION: Vec3 = vector(dimensions::IMU_POSITION);

/// The foot's collision box: half extents, m ([`nao::dimensions::FOOT_BOX`]).
pub const FOOT_HALF_EXTENTS: Vec3 = Vec3::new(
    FOOT_BOX.half_length as f32,
    FOOT_BOX.half_width as f32,
    FOOT_BOX.half_thickness as f32,
);
/// Centre of the foot box in the foot frame (left foot; y mirrored for the right), m: its bottom face is
/// the sole.
pub const FOOT_BOX_CENTRE: Vec3 = Vec3::new(
    FOOT_BOX.forward_offset as f32,
    0.0,
    -FOOT_HEIGHT + FOOT_HALF_EXTENTS.z,
);

/// The four FSR positions in the left foot frame (x, y at the sole), in LoLA order front-left,
/// front-right, rear-left, rear-right; mirrored in y for the right foot.
pub const FSR_POSITIONS: [[f32; 2]; 4] = {
    let [front_left, front_right, rear_left, rear_right] = dimensions::FSR_POSITIONS.to_array();
    [
        sole_point(front_left),
        sole_point(front_right),
        sole_point(rear_left),
        sole_point(rear_right),
    ]
};

const fn sole_point(point: SolePoint) -> [f32; 2] {
    [point.x as f32, point.y as f32]
}

const fn vector(position: Position) -> Vec3 {
    Vec3::new(position.x as f32, position.y as f32, position.z as f32)
}

/// Mass, centre of mass (in the link frame) and inertia about the centre of mass (full symmetric
/// matrix, kg·m²) of one link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkInertia {
    /// kg.
    pub mass: f32,
    /// Centre of mass, m.
    pub centre_of_mass: Vec3,
    /// [ixx, iyy, izz, ixy, ixz, iyz], kg·m².
    pub inertia: [f32; 6],
}

impl LinkInertia {
    /// A link of the model, narrowed to `f32`.
    pub const fn from_model(link: mass::LinkInertia) -> Self {
        let i = link.inertia;
        LinkInertia {
            mass: link.mass as f32,
            centre_of_mass: vector(link.centre_of_mass),
            inertia: [
                i.ixx as f32,
                i.iyy as f32,
                i.izz as f32,
                i.ixy as f32,
                i.ixz as f32,
                i.iyz as f32,
            ],
        }
    }

    /// A link of the model held fixed to the torso at the neck joint: its centre of mass moved from the
    /// neck frame into the torso frame.
    const fn on_the_neck(link: mass::LinkInertia) -> Self {
        let link = LinkInertia::from_model(link);
        let com = link.centre_of_mass;
        LinkInertia {
            centre_of_mass: Vec3::new(com.x, com.y, NECK_OFFSET_Z + com.z),
            ..link
        }
    }
}

const fn leg(links: mass::LegLinks<mass::LinkInertia>) -> [LinkInertia; 6] {
    let [pelvis, hip, thigh, tibia, ankle, foot] = links.to_array();
    [
        LinkInertia::from_model(pelvis),
        LinkInertia::from_model(hip),
        LinkInertia::from_model(thigh),
        LinkInertia::from_model(tibia),
        LinkInertia::from_model(ankle),
        LinkInertia::from_model(foot),
    ]
}

/// Torso, in the torso frame.
pub const TORSO: LinkInertia = LinkInertia::from_model(mass::TORSO);
/// Neck (HeadYaw link), held fixed to the torso; torso frame.
pub const NECK: LinkInertia = LinkInertia::on_the_neck(mass::NECK);
/// Head, held fixed to the torso at zero yaw and pitch; torso frame.
pub const HEAD: LinkInertia = LinkInertia::on_the_neck(mass::HEAD);
/// The left arm lumped into one rigid piece at its hanging pose, torso frame (the rigid arm model).
pub const LEFT_ARM: LinkInertia = LinkInertia::from_model(mass::LEFT_ARM);
/// The right arm lumped.
pub const RIGHT_ARM: LinkInertia = LinkInertia::from_model(mass::LEFT_ARM.mirrored());

/// Left leg links in chain order pelvis, hip, thigh, tibia, ankle, foot; each frame sits at its joint.
pub const LEFT_LEG: [LinkInertia; 6] = leg(mass::LEFT_LEG);
/// Right leg links, the left ones mirrored.
pub const RIGHT_LEG: [LinkInertia; 6] = leg(mass::LEFT_LEG.mirrored());

/// One leg's links by side index (0 left, 1 right), the order the body builder uses.
pub const LEGS: [[LinkInertia; 6]; 2] = [LEFT_LEG, RIGHT_LEG];

/// Shoulder joint (ShoulderPitch) of the left arm in the torso frame, m; the right one mirrors y.
pub const SHOULDER_OFFSET: Vec3 = vector(dimensions::SHOULDER_OFFSET);
/// The left elbow joints (ElbowYaw, ElbowRoll) in the bicep (ShoulderRoll) frame, m: UpperArmLength
/// forward, ElbowOffsetY out; the right one mirrors y.
pub const ELBOW_OFFSET: Vec3 = Vec3::new(NAO_ARM.upper_arm as f32, NAO_ARM.elbow_offset_y as f32, 0.0);
/// Elbow to the wrist along the forearm (LowerArmLength), m.
pub const LOWER_ARM_LENGTH: f32 = NAO_ARM.lower_arm as f32;
/// Wrist to the hand's centre along the forearm (HandOffsetX), m.
pub const HAND_OFFSET_X: f32 = NAO_ARM.hand_offset_x as f32;

/// Two links rigidly joined into one, in the first's frame: `b`'s frame sits at `b_origin` there. The
/// masses add, the centre of mass is their weighted mean and each inertia moves to it by the parallel-axis
/// theorem. Computed in `f64`, narrowed once.
const fn joined(a: mass::LinkInertia, b: mass::LinkInertia, b_origin: Position) -> mass::LinkInertia {
    let m = a.mass + b.mass;
    let (ca, cb) = (
        a.centre_of_mass,
        Position::new(
            b.centre_of_mass.x + b_origin.x,
            b.centre_of_mass.y + b_origin.y,
            b.centre_of_mass.z + b_origin.z,
        ),
    );
    let c = Position::new(
        (a.mass * ca.x + b.mass * cb.x) / m,
        (a.mass * ca.y + b.mass * cb.y) / m,
        (a.mass * ca.z + b.mass * cb.z) / m,
    );
    // Parallel axis for a part of mass `mass` whose centre lies at `d` from the joint centre of mass.
    const fn shifted(inertia: mass::Inertia, mass: f64, d: Position) -> mass::Inertia {
        mass::Inertia {
            ixx: inertia.ixx + mass * (d.y * d.y + d.z * d.z),
            iyy: inertia.iyy + mass * (d.x * d.x + d.z * d.z),
            izz: inertia.izz + mass * (d.x * d.x + d.y * d.y),
            ixy: inertia.ixy - mass * d.x * d.y,
            ixz: inertia.ixz - mass * d.x * d.z,
            iyz: inertia.iyz - mass * d.y * d.z,
        }
    }
    let ia = shifted(
        a.inertia,
        a.mass,
        Position::new(ca.x - c.x, ca.y - c.y, ca.z - c.z),
    );
    let ib = shifted(
        b.inertia,
        b.mass,
        Position::new(cb.x - c.x, cb.y - c.y, cb.z - c.z),
    );
    mass::LinkInertia {
        mass: m,
        centre_of_mass: c,
        inertia: mass::Inertia {
            ixx: ia.ixx + ib.ixx,
            iyy: ia.iyy + ib.iyy,
            izz: ia.izz + ib.izz,
            ixy: ia.ixy + ib.ixy,
            ixz: ia.ixz + ib.ixz,
            iyz: ia.iyz + ib.iyz,
        },
    }
}

const fn arm(links: mass::ArmLinks<mass::LinkInertia>) -> [LinkInertia; 4] {
    // WristYaw is not simulated: the hand rides on the forearm, its frame LowerArmLength forward.
    let forearm = joined(
        links.forearm,
        links.hand,
        Position::new(NAO_ARM.lower_arm, 0.0, 0.0),
    );
    [
        LinkInertia::from_model(links.shoulder),
        LinkInertia::from_model(links.bicep),
        LinkInertia::from_model(links.elbow),
        LinkInertia::from_model(forearm),
    ]
}

/// Left arm links in chain order shoulder, bicep, elbow, forearm with the hand; each frame sits at its
/// joint ([`nao::mass::LEFT_ARM_LINKS`]).
pub const LEFT_ARM_LINKS: [LinkInertia; 4] = arm(mass::LEFT_ARM_LINKS);
/// Right arm links, the left ones mirrored.
pub const RIGHT_ARM_LINKS: [LinkInertia; 4] = arm(mass::LEFT_ARM_LINKS.mirrored());
/// One arm's links by side index (0 left, 1 right).
pub const ARMS: [[LinkInertia; 4]; 2] = [LEFT_ARM_LINKS, RIGHT_ARM_LINKS];
