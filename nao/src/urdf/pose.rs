//! Rigid transforms for the URDF's kinematic tree: a unit quaternion and a translation, `f64`.
//!
//! Small on purpose: the crate depends on nothing but `protocol`, and the tree needs only axis-angle
//! rotations, composition and applying a transform to a point. The session's `foxglove.FrameTransforms`
//! and the tests' forward kinematics both use it, so what Foxglove draws is what the URDF describes.

use crate::dimensions::Position;

/// A rotation as a unit quaternion (`w` scalar part).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Quaternion {
    /// Scalar part.
    pub w: f64,
    /// x of the vector part.
    pub x: f64,
    /// y of the vector part.
    pub y: f64,
    /// z of the vector part.
    pub z: f64,
}

impl Quaternion {
    /// No rotation.
    pub const IDENTITY: Quaternion = Quaternion {
        w: 1.0,
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };

    /// A turn of `angle` radians about the unit vector `axis` (right-handed).
    pub fn about(axis: Position, angle: f64) -> Quaternion {
        let (sin, cos) = (angle / 2.0).sin_cos();
        Quaternion {
            w: cos,
            x: axis.x * sin,
            y: axis.y * sin,
            z: axis.z * sin,
        }
    }

    /// Roll about x, then pitch about y, then yaw about z, all about the fixed axes: `Rz(yaw)·Ry(pitch)·Rx(roll)`,
    /// URDF's `rpy` and the simulator's torso decomposition.
    pub fn from_roll_pitch_yaw(roll: f64, pitch: f64, yaw: f64) -> Quaternion {
        let x = Position::new(1.0, 0.0, 0.0);
        let y = Position::new(0.0, 1.0, 0.0);
        let z = Position::new(0.0, 0.0, 1.0);
        Quaternion::about(z, yaw)
            .then(Quaternion::about(y, pitch))
            .then(Quaternion::about(x, roll))
    }

    /// `self · other`: first `other`, then `self`, as rotations of a vector.
    pub fn then(self, other: Quaternion) -> Quaternion {
        let (a, b) = (self, other);
        Quaternion {
            w: a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
            x: a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
            y: a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
            z: a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
        }
    }

    /// `point` rotated.
    pub fn rotate(self, point: Position) -> Position {
        // v + 2w (u × v) + 2 u × (u × v), u the vector part.
        let (u, v) = (Position::new(self.x, self.y, self.z), point);
        let t = cross(u, v);
        let t = Position::new(2.0 * t.x, 2.0 * t.y, 2.0 * t.z);
        let ut = cross(u, t);
        Position::new(
            v.x + self.w * t.x + ut.x,
            v.y + self.w * t.y + ut.y,
            v.z + self.w * t.z + ut.z,
        )
    }
}

fn cross(a: Position, b: Position) -> Position {
    Position::new(
        a.y * b.z - a.z * b.y,
        a.z * b.x - a.x * b.z,
        a.x * b.y - a.y * b.x,
    )
}

/// Where a child frame is in its parent: `parent_point = rotation · child_point + translation`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// The child's origin in the parent frame, m.
    pub translation: Position,
    /// The child's axes in the parent frame.
    pub rotation: Quaternion,
}

impl Pose {
    /// The child frame coincides with the parent.
    pub const IDENTITY: Pose = Pose {
        translation: Position::new(0.0, 0.0, 0.0),
        rotation: Quaternion::IDENTITY,
    };

    /// The pose of a frame that is `child` in this one: `self ∘ child`.
    pub fn then(&self, child: &Pose) -> Pose {
        let moved = self.rotation.rotate(child.translation);
        Pose {
            translation: Position::new(
                self.translation.x + moved.x,
                self.translation.y + moved.y,
                self.translation.z + moved.z,
            ),
            rotation: self.rotation.then(child.rotation),
        }
    }

    /// A point of the child frame, in the parent frame.
    pub fn apply(&self, point: Position) -> Position {
        let moved = self.rotation.rotate(point);
        Position::new(
            self.translation.x + moved.x,
            self.translation.y + moved.y,
            self.translation.z + moved.z,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Position, b: Position) -> bool {
        (a.x - b.x).abs() < 1e-12 && (a.y - b.y).abs() < 1e-12 && (a.z - b.z).abs() < 1e-12
    }

    #[test]
    fn a_quarter_turn_about_z_takes_x_to_y_and_composes_like_matrices() {
        let z = Position::new(0.0, 0.0, 1.0);
        let quarter = Quaternion::about(z, std::f64::consts::FRAC_PI_2);
        assert!(close(
            quarter.rotate(Position::new(1.0, 0.0, 0.0)),
            Position::new(0.0, 1.0, 0.0)
        ));
        // Positive pitch turns x towards −z (the NAO convention of control::gait::kinematics).
        let pitch = Quaternion::from_roll_pitch_yaw(0.0, 0.3, 0.0);
        let turned = pitch.rotate(Position::new(1.0, 0.0, 0.0));
        assert!(close(turned, Position::new(0.3f64.cos(), 0.0, -(0.3f64.sin()))));
        // Rz·Ry·Rx applied to y: roll first.
        let rpy = Quaternion::from_roll_pitch_yaw(0.2, -0.4, 1.1);
        let stepwise =
            Quaternion::about(z, 1.1).rotate(Quaternion::about(Position::new(0.0, 1.0, 0.0), -0.4).rotate(
                Quaternion::about(Position::new(1.0, 0.0, 0.0), 0.2).rotate(Position::new(0.0, 1.0, 0.0)),
            ));
        assert!(close(rpy.rotate(Position::new(0.0, 1.0, 0.0)), stepwise));
    }

    #[test]
    fn composed_poses_apply_the_child_first() {
        let parent = Pose {
            translation: Position::new(0.0, 0.0, 1.0),
            rotation: Quaternion::about(Position::new(0.0, 0.0, 1.0), std::f64::consts::FRAC_PI_2),
        };
        let child = Pose {
            translation: Position::new(1.0, 0.0, 0.0),
            rotation: Quaternion::IDENTITY,
        };
        let point = parent.then(&child).apply(Position::new(1.0, 0.0, 0.0));
        assert!(close(point, Position::new(0.0, 2.0, 1.0)), "{point:?}");
    }
}
