//! Forward kinematics for the stick figures: the NAO's leg chain ([`nao::NAO_LEG`]: thigh 100 mm, tibia
//! 102.9 mm, foot height 45.19 mm, hips 50 mm either side) from the measured joints and torso angles, in
//! metres in a frame at the pelvis (X forward, Y left, Z up). The side view projects onto X–Z, the front
//! view onto Y–Z seen from the front, so the robot's left appears on the viewer's right.

use nao::NAO_LEG;
use nao::dimensions::HIP_TO_NECK_Z;
use protocol::{Leg, TorsoAngles};

use super::snapshot::PoseStatus;

/// Pelvis (hip height) up to the neck, drawn as the torso, m.
pub const TORSO_LENGTH: f64 = HIP_TO_NECK_Z;
/// Sole point to toe, as drawn (a drawing choice, not the model's foot), m.
pub const TOE_LENGTH: f64 = 0.10;
/// Sole point to heel, as drawn, m.
pub const HEEL_LENGTH: f64 = 0.05;

/// A point in the pelvis frame, m.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[allow(missing_docs)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

impl Point {
    /// Seen from the robot's left side: (forward, up).
    pub fn side(self) -> (f64, f64) {
        (self.x, self.z)
    }

    /// Seen from the front: (the viewer's right, which is the robot's left; up).
    pub fn front(self) -> (f64, f64) {
        (self.y, self.z)
    }

    fn plus(self, other: Point) -> Point {
        Point {
            x: self.x + other.x,
            y: self.y + other.y,
            z: self.z + other.z,
        }
    }
}

/// The points of one leg.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[allow(missing_docs)]
pub struct LegFigure {
    pub hip: Point,
    pub knee: Point,
    pub ankle: Point,
    /// Directly under the ankle, on the sole.
    pub sole: Point,
    pub toe: Point,
    pub heel: Point,
}

/// Both legs and the torso.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StickFigure {
    /// Top of the torso.
    pub neck: Point,
    /// The left leg.
    pub left: LegFigure,
    /// The right leg.
    pub right: LegFigure,
}

#[derive(Debug, Clone, Copy)]
struct Rotation([[f64; 3]; 3]);

impl Rotation {
    fn about_x(angle: f64) -> Rotation {
        let (sin, cos) = angle.sin_cos();
        Rotation([[1.0, 0.0, 0.0], [0.0, cos, -sin], [0.0, sin, cos]])
    }

    fn about_y(angle: f64) -> Rotation {
        let (sin, cos) = angle.sin_cos();
        Rotation([[cos, 0.0, sin], [0.0, 1.0, 0.0], [-sin, 0.0, cos]])
    }

    fn then(self, other: Rotation) -> Rotation {
        let (a, b) = (self.0, other.0);
        Rotation(std::array::from_fn(|row| {
            std::array::from_fn(|column| (0..3).map(|k| a[row][k] * b[k][column]).sum())
        }))
    }

    fn apply(self, x: f64, y: f64, z: f64) -> Point {
        let m = self.0;
        Point {
            x: m[0][0] * x + m[0][1] * y + m[0][2] * z,
            y: m[1][0] * x + m[1][1] * y + m[1][2] * z,
            z: m[2][0] * x + m[2][1] * y + m[2][2] * z,
        }
    }
}

/// A measured angle, or zero when it is not finite, so a bad reading draws a straight joint instead of
/// nothing at all.
fn angle(value: f32) -> f64 {
    if value.is_finite() { f64::from(value) } else { 0.0 }
}

fn leg(torso: Rotation, side_sign: f64, joints: &Leg<f32>) -> LegFigure {
    let hip = torso.apply(0.0, side_sign * NAO_LEG.hip_offset_y, 0.0);
    let thigh = torso
        .then(Rotation::about_x(angle(joints.hip_roll)))
        .then(Rotation::about_y(angle(joints.hip_pitch)));
    let knee = hip.plus(thigh.apply(0.0, 0.0, -NAO_LEG.thigh));
    let tibia = thigh.then(Rotation::about_y(angle(joints.knee_pitch)));
    let ankle = knee.plus(tibia.apply(0.0, 0.0, -NAO_LEG.tibia));
    let foot = tibia
        .then(Rotation::about_y(angle(joints.ankle_pitch)))
        .then(Rotation::about_x(angle(joints.ankle_roll)));
    let sole = ankle.plus(foot.apply(0.0, 0.0, -NAO_LEG.foot_height));
    LegFigure {
        hip,
        knee,
        ankle,
        sole,
        toe: sole.plus(foot.apply(TOE_LENGTH, 0.0, 0.0)),
        heel: sole.plus(foot.apply(-HEEL_LENGTH, 0.0, 0.0)),
    }
}

/// The stick figure for a measured pose.
pub fn stick_figure(pose: &PoseStatus) -> StickFigure {
    let TorsoAngles { roll, pitch } = pose.torso;
    let torso = Rotation::about_x(angle(roll)).then(Rotation::about_y(angle(pitch)));
    StickFigure {
        neck: torso.apply(0.0, 0.0, TORSO_LENGTH),
        left: leg(torso, 1.0, &pose.legs.left),
        right: leg(torso, -1.0, &pose.legs.right),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // A micrometre: the angles arrive as f32.
    const TOLERANCE: f64 = 1e-6;

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < TOLERANCE
    }

    #[test]
    fn straight_legs_hang_below_the_hips() {
        let figure = stick_figure(&PoseStatus::default());
        let depth = -(NAO_LEG.thigh + NAO_LEG.tibia + NAO_LEG.foot_height);
        assert!(close(figure.left.sole.z, depth) && close(figure.left.sole.x, 0.0));
        assert!(
            close(figure.left.hip.y, NAO_LEG.hip_offset_y)
                && close(figure.right.hip.y, -NAO_LEG.hip_offset_y)
        );
        assert!(close(figure.right.toe.x, TOE_LENGTH));
        assert!(close(figure.neck.z, TORSO_LENGTH));
    }

    #[test]
    fn negative_hip_pitch_swings_the_leg_forward_and_knee_bends_back() {
        let mut pose = PoseStatus::default();
        pose.legs.left.hip_pitch = -std::f32::consts::FRAC_PI_2;
        let figure = stick_figure(&pose);
        assert!(close(figure.left.knee.x, NAO_LEG.thigh), "{:?}", figure.left.knee);
        assert!(close(figure.left.knee.z, 0.0));

        let mut pose = PoseStatus::default();
        pose.legs.right.knee_pitch = 0.5;
        let figure = stick_figure(&pose);
        assert!(figure.right.ankle.x < 0.0);
        assert!(close(figure.right.ankle.x, -NAO_LEG.tibia * 0.5f64.sin()));
    }

    #[test]
    fn positive_left_hip_roll_moves_the_left_foot_outwards() {
        let mut pose = PoseStatus::default();
        pose.legs.left.hip_roll = 0.3;
        let figure = stick_figure(&pose);
        assert!(figure.left.ankle.y > NAO_LEG.hip_offset_y);
        assert!(close(figure.right.ankle.y, -NAO_LEG.hip_offset_y));
    }

    #[test]
    fn torso_pitch_leans_the_neck_forward_and_nan_draws_straight() {
        let mut pose = PoseStatus::default();
        pose.torso.pitch = 0.2;
        pose.legs.left.knee_pitch = f32::NAN;
        let figure = stick_figure(&pose);
        assert!(figure.neck.x > 0.0);
        assert!(figure.left.knee.x.is_finite());
        let straight = stick_figure(&PoseStatus {
            torso: pose.torso,
            ..PoseStatus::default()
        });
        assert_eq!(figure.left, straight.left);
    }
}
