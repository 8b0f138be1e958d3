//! Mass, centre of mass and inertia of the NAO H25 (V5/V6) links the simulator builds.
//!
//! Link masses are Aldebaran's published masses table; leg and arm centres of mass and inertias are the
//! BSD-licensed `nao_description` URDF's figures (its numbers only). The torso's centre of mass and inertia and the
//! lumped arm are approximations, stated where they are defined. The whole robot weighs 5.30 kg (tested).

use crate::dimensions::Position;

/// Inertia about a link's centre of mass, in its link frame: the six terms of the symmetric matrix, kg·m².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Inertia {
    /// About x.
    pub ixx: f64,
    /// About y.
    pub iyy: f64,
    /// About z.
    pub izz: f64,
    /// x-y product.
    pub ixy: f64,
    /// x-z product.
    pub ixz: f64,
    /// y-z product.
    pub iyz: f64,
}

impl Inertia {
    /// A diagonal inertia (principal axes along the link frame's), kg·m².
    pub const fn principal(ixx: f64, iyy: f64, izz: f64) -> Self {
        Inertia {
            ixx,
            iyy,
            izz,
            ixy: 0.0,
            ixz: 0.0,
            iyz: 0.0,
        }
    }
}

/// Mass, centre of mass (in the link frame) and inertia about the centre of mass of one link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkInertia {
    /// kg.
    pub mass: f64,
    /// Centre of mass in the link frame, m.
    pub centre_of_mass: Position,
    /// About the centre of mass, kg·m².
    pub inertia: Inertia,
}

impl LinkInertia {
    /// The same link on the right side: y mirrored, so the products ixy and iyz change sign.
    pub const fn mirrored(self) -> Self {
        let inertia = self.inertia;
        LinkInertia {
            mass: self.mass,
            centre_of_mass: self.centre_of_mass.mirrored(),
            inertia: Inertia {
                ixy: -inertia.ixy,
                iyz: -inertia.iyz,
                ..inertia
            },
        }
    }
}

const fn link(mass: f64, [x, y, z]: [f64; 3], [ixx, iyy, izz, ixy, ixz, iyz]: [f64; 6]) -> LinkInertia {
    LinkInertia {
        mass,
        centre_of_mass: Position::new(x, y, z),
        inertia: Inertia {
            ixx,
            iyy,
            izz,
            ixy,
            ixz,
            iyz,
        },
    }
}

/// Torso, in the torso frame: the published mass; centre of mass and principal inertia approximated from
/// the URDF.
pub const TORSO: LinkInertia = LinkInertia {
    mass: 1.04956,
    centre_of_mass: Position::new(-0.00413, 0.0, 0.04342),
    inertia: Inertia::principal(0.00506, 0.00488, 0.00161),
};

/// Neck (the HeadYaw link), in the neck frame ([`crate::dimensions::NECK_OFFSET_Z`] above the torso frame).
pub const NECK: LinkInertia = LinkInertia {
    mass: 0.07842,
    centre_of_mass: Position::new(0.0, 0.0, -0.02742),
    inertia: Inertia::principal(7.4993e-5, 7.6e-5, 5.53e-6),
};

/// Head (the HeadPitch link), in the neck frame at zero head yaw and pitch.
pub const HEAD: LinkInertia = link(
    0.60533,
    [-0.00112, 0.0, 0.05258],
    [
        0.0026313,
        0.00249112,
        0.000985736,
        8.78814e-6,
        4.09847e-5,
        -2.99579e-5,
    ],
);

/// The left arm lumped into one rigid piece at its hanging pose, in the torso frame: the sum of shoulder,
/// bicep, elbow, forearm and hand masses (0.57858 kg), centre of mass 9 cm below the shoulder, the
/// inertia of a 20 cm rod. An approximation for a rigid arm; [`LEFT_ARM_LINKS`] has the links one by one.
pub const LEFT_ARM: LinkInertia = LinkInertia {
    mass: 0.57858,
    centre_of_mass: Position::new(0.005, 0.108, 0.010),
    inertia: Inertia::principal(0.00200, 0.00200, 0.00012),
};

/// Something for each link of one arm, in chain order from the torso to the hand.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmLinks<T> {
    /// After ShoulderPitch (`LShoulder`).
    pub shoulder: T,
    /// After ShoulderRoll (`LBicep`): the upper arm.
    pub bicep: T,
    /// After ElbowYaw (`LElbow`).
    pub elbow: T,
    /// After ElbowRoll (`LForeArm`).
    pub forearm: T,
    /// After WristYaw (`l_wrist`): the hand, in the wrist frame
    /// ([`crate::dimensions::ArmDimensions::lower_arm`] forward of the elbow).
    pub hand: T,
}

impl<T: Copy> ArmLinks<T> {
    /// The links in chain order: shoulder, bicep, elbow, forearm, hand.
    pub const fn to_array(self) -> [T; 5] {
        [self.shoulder, self.bicep, self.elbow, self.forearm, self.hand]
    }
}

impl ArmLinks<LinkInertia> {
    /// The same arm on the right side: every link mirrored.
    pub const fn mirrored(self) -> Self {
        ArmLinks {
            shoulder: self.shoulder.mirrored(),
            bicep: self.bicep.mirrored(),
            elbow: self.elbow.mirrored(),
            forearm: self.forearm.mirrored(),
            hand: self.hand.mirrored(),
        }
    }
}

/// The left arm's links: masses from Aldebaran's "NAO - Masses" page (H25 V5/V6: LShoulder 0.09304,
/// LBicep 0.15777, LElbow 0.06483, LForeArm 0.07761, LHand 0.18533 kg, 0.57858 kg in all, the
/// [`LEFT_ARM`] lump); centres of mass and inertias from the BSD-licensed `nao_description` URDF for the
/// V5 (`naoV50_generated_urdf/nao_arms.xacro`, its numbers only), which match the masses page. Each link
/// frame sits at the joint that moves it, axes as the torso's at zero joint angles (the arm then points
/// forward). The right arm is [`ArmLinks::mirrored`]: the URDF's right-arm products of inertia differ
/// slightly from a mirror, by less than 6e-5 kg·m².
pub const LEFT_ARM_LINKS: ArmLinks<LinkInertia> = ArmLinks {
    shoulder: link(
        0.09304,
        [-0.00165, -0.02663, 0.00014],
        [
            1.83025e-5,
            1.39005e-5,
            2.01862e-5,
            2.06011e-6,
            1.88776e-9,
            -3.66592e-7,
        ],
    ),
    bicep: link(
        0.15777,
        [0.02455, 0.00563, 0.0033],
        [
            8.7181e-5,
            0.000274712,
            0.000241812,
            -2.53381e-5,
            -1.4213e-5,
            4.71439e-7,
        ],
    ),
    elbow: link(
        0.06483,
        [-0.02744, 0.0, -0.00014],
        [5.59588e-6, 2.66179e-5, 2.76294e-5, 4.21e-9, 2.92241e-7, -1.84e-9],
    ),
    forearm: link(
        0.07761,
        [0.02556, 0.00281, 0.00076],
        [
            2.46746e-5, 3.83837e-5, 3.59708e-5, 3.23152e-6, 1.58221e-6, 1.39194e-7,
        ],
    ),
    hand: link(
        0.18533,
        [0.03434, -0.00088, 0.00308],
        [
            6.86477e-5,
            0.000135756,
            0.000133228,
            1.15465e-7,
            -2.87254e-6,
            2.67539e-6,
        ],
    ),
};

/// Something for each link of one leg, in chain order from the torso to the sole.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegLinks<T> {
    /// After HipYawPitch.
    pub pelvis: T,
    /// After HipRoll.
    pub hip: T,
    /// After HipPitch.
    pub thigh: T,
    /// After KneePitch.
    pub tibia: T,
    /// After AnklePitch.
    pub ankle: T,
    /// After AnkleRoll.
    pub foot: T,
}

impl<T: Copy> LegLinks<T> {
    /// The links in chain order: pelvis, hip, thigh, tibia, ankle, foot.
    pub const fn to_array(self) -> [T; 6] {
        [
            self.pelvis,
            self.hip,
            self.thigh,
            self.tibia,
            self.ankle,
            self.foot,
        ]
    }
}

impl LegLinks<LinkInertia> {
    /// The same leg on the right side: every link mirrored.
    pub const fn mirrored(self) -> Self {
        LegLinks {
            pelvis: self.pelvis.mirrored(),
            hip: self.hip.mirrored(),
            thigh: self.thigh.mirrored(),
            tibia: self.tibia.mirrored(),
            ankle: self.ankle.mirrored(),
            foot: self.foot.mirrored(),
        }
    }
}

/// The left leg's links (URDF); each link frame sits at the joint that moves it.
pub const LEFT_LEG: LegLinks<LinkInertia> = LegLinks {
    pelvis: link(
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
    hip: link(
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
    // docs/nao.md's mass table gives 0.38978 kg; the model keeps the 0.38968 kg the simulator has always
    // used, since its measured standing and walking figures were taken with it.
    thigh: link(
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
    tibia: link(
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
    ankle: link(
        0.13416,
        [0.00045, 0.00029, 0.00685],
        [
            3.85098e-5, 7.42653e-5, 5.48654e-5, -2.634e-8, 3.86194e-6, 1.834e-8,
        ],
    ),
    foot: link(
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
};

/// Total mass of the model (torso, neck, head, two arms, two legs), kg.
pub fn total_mass() -> f64 {
    let legs: f64 = LEFT_LEG.to_array().iter().map(|link| link.mass).sum();
    TORSO.mass + NECK.mass + HEAD.mass + 2.0 * LEFT_ARM.mass + 2.0 * legs
}
