//! Link lengths and sensor positions of the NAO H25 (V5/V6), in metres.
//!
//! The lengths are Aldebaran's published link table (HipOffsetY, HipOffsetZ, ThighLength, TibiaLength,
//! FootHeight, NeckOffsetZ, ShoulderOffsetY/Z); the IMU and FSR positions are Aldebaran's sensor layout.
//! The origin is the torso frame on the body's centre line, `HipOffsetZ` above the hip joints; x forward,
//! y left, z up. At zero joint angles the legs hang straight down.

/// A point or offset in a frame named where it is used, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Position {
    /// Forward.
    pub x: f64,
    /// Left.
    pub y: f64,
    /// Up.
    pub z: f64,
}

impl Position {
    /// The point `(x, y, z)`.
    pub const fn new(x: f64, y: f64, z: f64) -> Self {
        Position { x, y, z }
    }

    /// The same point on the right side: y mirrored.
    pub const fn mirrored(self) -> Self {
        Position::new(self.x, -self.y, self.z)
    }
}

/// Link lengths of one NAO leg, in metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegDimensions {
    /// Lateral distance from the waist centre line to each hip joint.
    pub hip_offset_y: f64,
    /// Vertical distance from the waist origin down to the hip joints.
    pub hip_offset_z: f64,
    /// Hip joint to knee joint.
    pub thigh: f64,
    /// Knee joint to ankle joint.
    pub tibia: f64,
    /// Ankle joint down to the sole.
    pub foot_height: f64,
}

/// The NAO V5/V6 leg: HipOffsetY 50 mm, HipOffsetZ 85 mm, ThighLength 100 mm, TibiaLength 102.9 mm,
/// FootHeight 45.19 mm.
pub const NAO_LEG: LegDimensions = LegDimensions {
    hip_offset_y: 0.050,
    hip_offset_z: 0.085,
    thigh: 0.100,
    tibia: 0.1029,
    foot_height: 0.04519,
};

/// Neck joint (HeadYaw) above the torso frame, m.
pub const NECK_OFFSET_Z: f64 = 0.1265;

/// Hip joints up to the neck joint (HipOffsetZ + NeckOffsetZ), m: the torso as a stick figure draws it.
pub const HIP_TO_NECK_Z: f64 = NAO_LEG.hip_offset_z + NECK_OFFSET_Z;

/// The left shoulder joint in the torso frame (ShoulderOffsetY 98 mm, ShoulderOffsetZ 100 mm); the right
/// one mirrors y, m.
pub const SHOULDER_OFFSET: Position = Position::new(0.0, 0.098, 0.100);

/// The inertial unit in the torso frame, m.
pub const IMU_POSITION: Position = Position::new(-0.008, 0.006, 0.027);

/// The foot's sole plate as a box in the left foot (AnkleRoll) frame, m. Its bottom face is the sole,
/// [`LegDimensions::foot_height`] below the ankle; it reaches further in front of the ankle than behind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootBox {
    /// Half the sole's length along x.
    pub half_length: f64,
    /// Half the sole's width along y.
    pub half_width: f64,
    /// Half the plate's thickness along z.
    pub half_thickness: f64,
    /// How far the box's centre lies in front of the ankle (x); it is centred in y.
    pub forward_offset: f64,
}

/// The NAO's foot: a 15.5 cm by 9 cm sole, its centre 22.5 mm in front of the ankle, 2 cm thick.
pub const FOOT_BOX: FootBox = FootBox {
    half_length: 0.0775,
    half_width: 0.045,
    half_thickness: 0.010,
    forward_offset: 0.0225,
};

/// A point on the sole, in the left foot frame's x and y, m.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolePoint {
    /// Forward of the ankle.
    pub x: f64,
    /// Left of the ankle.
    pub y: f64,
}

/// Where the four force-sensitive resistors (FSR) of the left foot sit; the right foot mirrors y (its
/// front-left sensor is the mirror of the left foot's front-right one).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FsrLayout {
    /// Front, towards the foot's left edge.
    pub front_left: SolePoint,
    /// Front, towards the right edge.
    pub front_right: SolePoint,
    /// Rear, towards the left edge.
    pub rear_left: SolePoint,
    /// Rear, towards the right edge.
    pub rear_right: SolePoint,
}

impl FsrLayout {
    /// The four positions in LoLA order: front-left, front-right, rear-left, rear-right.
    pub const fn to_array(self) -> [SolePoint; 4] {
        [self.front_left, self.front_right, self.rear_left, self.rear_right]
    }
}

/// The left foot's FSR positions (Aldebaran's FSR layout).
pub const FSR_POSITIONS: FsrLayout = FsrLayout {
    front_left: SolePoint {
        x: 0.07025,
        y: 0.0299,
    },
    front_right: SolePoint {
        x: 0.07025,
        y: -0.0231,
    },
    rear_left: SolePoint {
        x: -0.03025,
        y: 0.0299,
    },
    rear_right: SolePoint {
        x: -0.02965,
        y: -0.0191,
    },
};
