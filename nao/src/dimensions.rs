//! Link lengths and sensor positions of the NAO H25 (V5/V6), in metres.
//!
//! The lengths are Aldebaran's published link table (HipOffsetY, HipOffsetZ, ThighLength, TibiaLength,
//! FootHeight, NeckOffsetZ, ShoulderOffsetY/Z, and the arm's UpperArmLength, ElbowOffsetY, LowerArmLength,
//! HandOffsetX/Z); the IMU and FSR positions are Aldebaran's sensor layout.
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

/// Link lengths of one NAO arm (Aldebaran's "Links" page for the H25 V5/V6: UpperArmLength, ElbowOffsetY,
/// LowerArmLength, HandOffsetX, HandOffsetZ), m. Left arm; the right one mirrors y.
///
/// At zero joint angles the arm points straight forward (x). ShoulderPitch turns about y and
/// ShoulderRoll about z at [`SHOULDER_OFFSET`]; the elbow sits `upper_arm` forward and `elbow_offset_y` to
/// the side of the shoulder, where ElbowYaw turns about x and ElbowRoll about z; WristYaw (about x) sits
/// `lower_arm` forward of the elbow and the hand's centre `hand_offset_x` forward, `hand_offset_z` below it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmDimensions {
    /// Shoulder to elbow along the arm (UpperArmLength).
    pub upper_arm: f64,
    /// Elbow's lateral offset from the shoulder (ElbowOffsetY), outward on the left arm.
    pub elbow_offset_y: f64,
    /// Elbow to wrist along the forearm (LowerArmLength).
    pub lower_arm: f64,
    /// Wrist to the hand's centre along the forearm (HandOffsetX).
    pub hand_offset_x: f64,
    /// Hand's centre below the forearm axis (HandOffsetZ).
    pub hand_offset_z: f64,
}

/// The NAO V5/V6 arm: UpperArmLength 105 mm, ElbowOffsetY 15 mm, LowerArmLength 55.95 mm, HandOffsetX
/// 57.75 mm, HandOffsetZ 12.31 mm.
pub const NAO_ARM: ArmDimensions = ArmDimensions {
    upper_arm: 0.105,
    elbow_offset_y: 0.015,
    lower_arm: 0.05595,
    hand_offset_x: 0.05775,
    hand_offset_z: 0.01231,
};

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
