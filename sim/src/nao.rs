//! The NAO H25 (V5/V6) body as the simulator builds it: link offsets, masses, centres of mass, inertias,
//! the stand pose, the IMU and FSR positions.
//!
//! Lengths, masses and leg inertias are REFERENCE.md §2 and the BSD-licensed `nao_description` URDF (its
//! numbers only: every mesh is replaced by a box, capsule or ball). The torso inertia and the lumped arm
//! model are approximations, stated where they are defined. Frames follow the NAO: x forward, y left, z up,
//! origin at the torso frame; at zero joint angles the legs hang straight down.

use rapier3d::math::Vector as Vec3;

/// Hip joints' lateral offset from the torso frame, m.
pub const HIP_OFFSET_Y: f32 = 0.050;
/// Hip joints' drop below the torso frame, m.
pub const HIP_OFFSET_Z: f32 = 0.085;
/// Hip to knee, m.
pub const THIGH_LENGTH: f32 = 0.100;
/// Knee to ankle, m.
pub const TIBIA_LENGTH: f32 = 0.1029;
/// Ankle to sole, m.
pub const FOOT_HEIGHT: f32 = 0.04519;
/// Neck joint above the torso frame, m.
pub const NECK_OFFSET_Z: f32 = 0.1265;
/// Shoulder joints in the torso frame (y is mirrored for the right arm), m.
pub const SHOULDER_OFFSET: Vec3 = Vec3::new(0.0, 0.098, 0.100);
/// The inertial unit in the torso frame, m.
pub const IMU_POSITION: Vec3 = Vec3::new(-0.008, 0.006, 0.027);

/// The foot's collision box: half extents and centre in the foot (ankle) frame, m. The sole is a 16 cm
/// by 9 cm plate, longer in front of the ankle than behind it.
pub const FOOT_HALF_EXTENTS: Vec3 = Vec3::new(0.0775, 0.045, 0.010);
/// Centre of the foot box in the foot frame (left foot; y mirrored for the right), m.
pub const FOOT_BOX_CENTRE: Vec3 = Vec3::new(0.0225, 0.0, -FOOT_HEIGHT + 0.010);

/// The four FSR positions in the left foot frame (x, y at the sole), in LoLA order front-left,
/// front-right, rear-left, rear-right; mirrored in y for the right foot. From Aldebaran's FSR layout.
pub const FSR_POSITIONS: [[f32; 2]; 4] = [
    [0.07025, 0.0299],
    [0.07025, -0.0231],
    [-0.03025, 0.0299],
    [-0.02965, -0.0191],
];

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
    /// The same link on the right side: y mirrored, so ixy and iyz change sign.
    pub fn mirrored(self) -> Self {
        let [ixx, iyy, izz, ixy, ixz, iyz] = self.inertia;
        LinkInertia {
            mass: self.mass,
            centre_of_mass: Vec3::new(
                self.centre_of_mass.x,
                -self.centre_of_mass.y,
                self.centre_of_mass.z,
            ),
            inertia: [ixx, iyy, izz, -ixy, ixz, -iyz],
        }
    }
}

const fn link(mass: f32, com: [f32; 3], inertia: [f32; 6]) -> LinkInertia {
    LinkInertia {
        mass,
        centre_of_mass: Vec3::new(com[0], com[1], com[2]),
        inertia,
    }
}

/// Torso: mass from REFERENCE §2; centre of mass and principal inertia approximated from the URDF.
pub const TORSO: LinkInertia = link(
    1.04956,
    [-0.00413, 0.0, 0.04342],
    [0.00506, 0.00488, 0.00161, 0.0, 0.0, 0.0],
);
/// Neck (HeadYaw link), held fixed to the torso.
pub const NECK: LinkInertia = link(
    0.07842,
    [0.0, 0.0, NECK_OFFSET_Z - 0.02742],
    [7.4993e-5, 7.6e-5, 5.53e-6, 0.0, 0.0, 0.0],
);
/// Head, held fixed to the torso at zero yaw and pitch.
pub const HEAD: LinkInertia = link(
    0.60533,
    [-0.00112, 0.0, NECK_OFFSET_Z + 0.05258],
    [
        0.0026313,
        0.00249112,
        0.000985736,
        8.78814e-6,
        4.09847e-5,
        -2.99579e-5,
    ],
);
/// One arm lumped into one rigid piece at its hanging stand pose: the sum of shoulder, bicep, elbow,
/// forearm and hand masses (0.57858 kg), centre of mass 9 cm below the shoulder, inertia of a 20 cm rod.
pub const LEFT_ARM: LinkInertia = link(
    0.57858,
    [0.005, 0.108, 0.010],
    [0.00200, 0.00200, 0.00012, 0.0, 0.0, 0.0],
);

/// Left leg links (URDF), in order pelvis, hip, thigh, tibia, ankle, foot; each frame sits at its joint.
pub const LEFT_LEG: [LinkInertia; 6] = [
    link(
        0.06981,
        [-0.00781, -0.01114, 0.02661],
        [
            8.15023e-5,
            1.01326e-4,
            6.26236e-5,
            -4.99449e-6,
            1.27482e-5,
            2.34547e-5,
        ],
    ),
    link(
        0.14053,
        [-0.01549, 0.00029, -0.00515],
        [
            2.75835e-5,
            9.82706e-5,
            8.80997e-5,
            -2.233e-8,
            -4.08164e-6,
            -4.19e-9,
        ],
    ),
    link(
        0.38968,
        [0.00138, 0.00221, -0.05373],
        [
            0.00163672,
            0.00159107,
            0.000303743,
            9.2451e-7,
            8.53067e-5,
            3.83616e-5,
        ],
    ),
    link(
        0.30142,
        [0.00453, 0.00225, -0.04936],
        [
            0.00118208,
            0.00112865,
            0.000193227,
            6.3362e-7,
            3.6497e-5,
            3.94952e-5,
        ],
    ),
    link(
        0.13416,
        [0.00045, 0.00029, 0.00685],
        [
            3.85098e-5, 7.42653e-5, 5.48654e-5, -2.634e-8, 3.86194e-6, 1.834e-8,
        ],
    ),
    link(
        0.17184,
        [0.02542, 0.0033, -0.03239],
        [
            0.000269442,
            0.000644343,
            0.000525757,
            -5.69572e-6,
            0.000139379,
            1.87409e-5,
        ],
    ),
];

/// Stand pose of the arms (reported as their measured positions; the arms do not move): hanging down,
/// slightly away from the body. Left values; the right arm mirrors roll and yaw.
pub const ARM_STAND: [f32; 6] = [1.50, 0.10, -1.20, -0.10, 0.0, 0.0];

/// Knee bend of the start pose, rad. The hips and ankles take minus half of it each (−0.4, 0.8, −0.4),
/// which keeps the torso upright and the soles flat.
pub const STAND_KNEE: f32 = 0.8;

/// Total mass of the model, kg.
pub fn total_mass() -> f32 {
    let legs: f32 = LEFT_LEG.iter().map(|l| l.mass).sum();
    TORSO.mass + NECK.mass + HEAD.mass + 2.0 * LEFT_ARM.mass + 2.0 * legs
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn total_mass_matches_the_documented_robot() {
        let mass = total_mass();
        assert!((mass - 5.3).abs() < 0.05, "total mass {mass}");
    }

    #[test]
    fn mirroring_flips_only_lateral_terms() {
        let right = LEFT_LEG[2].mirrored();
        assert_eq!(right.centre_of_mass.y, -LEFT_LEG[2].centre_of_mass.y);
        assert_eq!(right.inertia[3], -LEFT_LEG[2].inertia[3]);
        assert_eq!(right.inertia[4], LEFT_LEG[2].inertia[4]);
    }
}
