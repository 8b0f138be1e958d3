//! Closed-form forward and inverse kinematics of one NAO leg with HipYawPitch held at zero.
//!
//! Frames: the *waist frame* has its origin on the torso's centre line, `HipOffsetZ` above the hip joints,
//! X forward, Y left, Z up. A leg is the chain hip roll (about X) → hip pitch (about Y) → thigh → knee pitch
//! (about Y) → tibia → ankle pitch (about Y) → ankle roll (about X) → foot height down to the sole. Positive
//! pitch turns X towards −Z (the NAO convention: negative hip pitch swings the leg forward, positive knee
//! pitch bends the knee). This is the same chain as the D-H table in [`super::denavit_hartenberg`], which a
//! test checks against it.
//!
//! With HipYawPitch fixed the leg has five joints, so [`inverse`] reaches five numbers of a foot pose: the
//! sole position (3) and the direction of the sole's normal (2, as [`FootPose::pitch`] and
//! [`FootPose::roll`]). The foot's yaw about its own normal ([`FootPose::yaw`]) then follows from the joints
//! and [`inverse`] ignores it; it stays below a degree in the straight gait's workspace. Poses with a
//! commanded yaw go through the shared HipYawPitch joint: see [`super::coupled`].

use nalgebra::{Matrix3, Vector3};
use nao::joint_limits::JOINT_LIMITS;
use protocol::{Leg, Side};

// The leg's dimensions live with the rest of the body model in `nao`; re-exported so that callers of the
// kinematics find them here too.
pub use nao::{LegDimensions, NAO_LEG};

/// Where a sole is, in the waist frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootPose {
    /// Centre of the sole, metres, waist frame.
    pub position: Vector3<f64>,
    /// Pitch of the sole's normal, rad: the normal is `R_y(pitch)·R_x(roll)·Z`.
    pub pitch: f64,
    /// Roll of the sole's normal, rad.
    pub roll: f64,
    /// Rotation of the sole about its own normal, rad, positive turning the toes to the left: the sole's
    /// orientation is `R_y(pitch)·R_x(roll)·R_z(yaw)`, so the yaw never changes the normal.
    pub yaw: f64,
}

impl FootPose {
    /// The sole's unit normal (pointing from the sole up into the leg), waist frame.
    pub fn normal(&self) -> Vector3<f64> {
        let (sin_pitch, cos_pitch) = self.pitch.sin_cos();
        let (sin_roll, cos_roll) = self.roll.sin_cos();
        Vector3::new(sin_pitch * cos_roll, -sin_roll, cos_pitch * cos_roll)
    }

    /// The sole's orientation (columns are the foot's X, Y, Z axes in the waist frame).
    pub fn orientation(&self) -> Matrix3<f64> {
        rotation_y(self.pitch) * rotation_x(self.roll) * rotation_z(self.yaw)
    }

    /// The pose with this `position` and the sole's `orientation` (columns: the foot's axes).
    pub fn from_orientation(position: Vector3<f64>, orientation: &Matrix3<f64>) -> FootPose {
        let normal = orientation.column(2);
        let pitch = normal.x.atan2(normal.z);
        let roll = (-normal.y).atan2(normal.x.hypot(normal.z));
        // What is left after pitch and roll is a rotation about the normal.
        let about_normal = (rotation_y(pitch) * rotation_x(roll)).transpose() * orientation;
        FootPose {
            position,
            pitch,
            roll,
            yaw: about_normal[(1, 0)].atan2(about_normal[(0, 0)]),
        }
    }

    /// Whether every number is finite.
    pub fn is_finite(&self) -> bool {
        self.position.iter().all(|value| value.is_finite())
            && self.pitch.is_finite()
            && self.roll.is_finite()
            && self.yaw.is_finite()
    }
}

/// Why a foot pose has no leg configuration.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum KinematicsError {
    /// A coordinate of the requested pose is NaN or infinite.
    #[error("{side:?} foot pose is not finite: {pose:?}")]
    NotFinite {
        /// The leg.
        side: Side,
        /// The requested pose.
        pose: FootPose,
    },
    /// The ankle would be farther from (or nearer to) the hip than the thigh and tibia allow.
    #[error("{side:?} ankle is {distance:.4} m from the hip; the leg reaches {minimum:.4}..{maximum:.4} m")]
    OutOfReach {
        /// The leg.
        side: Side,
        /// Hip-to-ankle distance asked for.
        distance: f64,
        /// Shortest reachable distance.
        minimum: f64,
        /// Longest reachable distance.
        maximum: f64,
    },
    /// The ankle would be level with or above the hip, where the hip-roll solution flips.
    #[error("{side:?} ankle is not below the hip (hip-to-ankle z = {height:.4} m)")]
    AnkleAboveHip {
        /// The leg.
        side: Side,
        /// Vertical hip-to-ankle component in the waist frame.
        height: f64,
    },
    /// The solution exists but a joint would leave its limit.
    #[error("{side:?} {joint} would be {value:.4} rad, outside {minimum:.4}..{maximum:.4}")]
    JointLimit {
        /// The leg.
        side: Side,
        /// The joint's name.
        joint: &'static str,
        /// The solved angle.
        value: f64,
        /// Its lower limit.
        minimum: f64,
        /// Its upper limit.
        maximum: f64,
    },
}

pub(crate) fn rotation_z(angle: f64) -> Matrix3<f64> {
    let (sin, cos) = angle.sin_cos();
    Matrix3::new(cos, -sin, 0.0, sin, cos, 0.0, 0.0, 0.0, 1.0)
}

pub(crate) fn rotation_x(angle: f64) -> Matrix3<f64> {
    let (sin, cos) = angle.sin_cos();
    Matrix3::new(1.0, 0.0, 0.0, 0.0, cos, -sin, 0.0, sin, cos)
}

pub(crate) fn rotation_y(angle: f64) -> Matrix3<f64> {
    let (sin, cos) = angle.sin_cos();
    Matrix3::new(cos, 0.0, sin, 0.0, 1.0, 0.0, -sin, 0.0, cos)
}

pub(crate) fn side_sign(side: Side) -> f64 {
    match side {
        Side::Left => 1.0,
        Side::Right => -1.0,
    }
}

/// The hip joint's position in the waist frame.
pub fn hip_position(dimensions: &LegDimensions, side: Side) -> Vector3<f64> {
    Vector3::new(
        0.0,
        side_sign(side) * dimensions.hip_offset_y,
        -dimensions.hip_offset_z,
    )
}

/// The sole's full orientation (columns are the foot's X, Y, Z axes in the waist frame).
pub fn foot_orientation(leg: &Leg<f64>) -> Matrix3<f64> {
    rotation_x(leg.hip_roll)
        * rotation_y(leg.hip_pitch + leg.knee_pitch + leg.ankle_pitch)
        * rotation_x(leg.ankle_roll)
}

/// Forward kinematics: the sole pose produced by a leg configuration.
pub fn forward(dimensions: &LegDimensions, side: Side, leg: &Leg<f64>) -> FootPose {
    let down = |length: f64| Vector3::new(0.0, 0.0, -length);
    let thigh = rotation_x(leg.hip_roll) * rotation_y(leg.hip_pitch);
    let shank = thigh * rotation_y(leg.knee_pitch);
    let foot = shank * rotation_y(leg.ankle_pitch) * rotation_x(leg.ankle_roll);
    let position = hip_position(dimensions, side)
        + thigh * down(dimensions.thigh)
        + shank * down(dimensions.tibia)
        + foot * down(dimensions.foot_height);
    FootPose::from_orientation(position, &foot)
}

/// Angle of a downward-pointing vector in the X-Z plane, measured so that `R_y(θ)` adds θ to it.
fn sagittal_angle(x: f64, z: f64) -> f64 {
    (-x).atan2(-z)
}

/// Inverse kinematics with HipYawPitch at 0: the leg configuration that puts the sole at `pose`'s position
/// with `pose`'s normal (its yaw is not controlled and is ignored), with every joint checked against
/// [`JOINT_LIMITS`]. The knee is always bent forward (knee pitch ≥ 0), which makes the solution unique.
pub fn inverse(dimensions: &LegDimensions, side: Side, pose: &FootPose) -> Result<Leg<f64>, KinematicsError> {
    if !pose.is_finite() {
        return Err(KinematicsError::NotFinite { side, pose: *pose });
    }
    let normal = pose.normal();
    let ankle = pose.position + normal * dimensions.foot_height;
    let hip_to_ankle = ankle - hip_position(dimensions, side);
    if hip_to_ankle.z >= 0.0 {
        return Err(KinematicsError::AnkleAboveHip {
            side,
            height: hip_to_ankle.z,
        });
    }
    let hip_roll = hip_to_ankle.y.atan2(-hip_to_ankle.z);
    let in_leg_plane = rotation_x(-hip_roll) * hip_to_ankle;
    let distance = hip_to_ankle.norm();
    let (thigh, tibia) = (dimensions.thigh, dimensions.tibia);
    let maximum = thigh + tibia;
    let minimum = (thigh - tibia).abs();
    if distance > maximum || distance < minimum {
        return Err(KinematicsError::OutOfReach {
            side,
            distance,
            minimum,
            maximum,
        });
    }
    let cosine = (distance * distance - thigh * thigh - tibia * tibia) / (2.0 * thigh * tibia);
    let knee_pitch = cosine.clamp(-1.0, 1.0).acos();
    // The thigh and tibia with the hip pitch at zero, seen in the leg plane.
    let unrotated_x = -tibia * knee_pitch.sin();
    let unrotated_z = -thigh - tibia * knee_pitch.cos();
    let hip_pitch = sagittal_angle(in_leg_plane.x, in_leg_plane.z) - sagittal_angle(unrotated_x, unrotated_z);
    let shank = rotation_x(hip_roll) * rotation_y(hip_pitch + knee_pitch);
    let local_normal = shank.transpose() * normal;
    let ankle_pitch = local_normal.x.atan2(local_normal.z);
    let ankle_roll = (-local_normal.y).atan2(local_normal.x.hypot(local_normal.z));
    let leg = Leg {
        hip_roll,
        hip_pitch,
        knee_pitch,
        ankle_pitch,
        ankle_roll,
    };
    check_limits(side, &leg)?;
    Ok(leg)
}

/// Fails with the first joint of `leg` outside [`JOINT_LIMITS`].
pub fn check_limits(side: Side, leg: &Leg<f64>) -> Result<(), KinematicsError> {
    const NAMES: [&str; 5] = ["hip_roll", "hip_pitch", "knee_pitch", "ankle_pitch", "ankle_roll"];
    let limits = JOINT_LIMITS.legs.side(side).to_array();
    for ((name, range), value) in NAMES.iter().zip(limits).zip(leg.to_array()) {
        let (minimum, maximum) = (f64::from(range.min), f64::from(range.max));
        if !(minimum..=maximum).contains(&value) {
            return Err(KinematicsError::JointLimit {
                side,
                joint: name,
                value,
                minimum,
                maximum,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn leg_strategy(side: Side) -> impl Strategy<Value = Leg<f64>> {
        let limits = JOINT_LIMITS
            .legs
            .side(side)
            .map(|range| (f64::from(range.min), f64::from(range.max)));
        // Away from the straight knee, where the hip pitch becomes ill-conditioned.
        (
            limits.hip_roll.0..limits.hip_roll.1,
            -1.2..0.4f64,
            0.05..2.0f64,
            limits.ankle_pitch.0..limits.ankle_pitch.1,
            limits.ankle_roll.0..limits.ankle_roll.1,
        )
            .prop_map(|(hip_roll, hip_pitch, knee_pitch, ankle_pitch, ankle_roll)| Leg {
                hip_roll: hip_roll * 0.9,
                hip_pitch,
                knee_pitch,
                ankle_pitch: ankle_pitch * 0.9,
                ankle_roll: ankle_roll * 0.9,
            })
    }

    fn assert_pose_close(expected: &FootPose, actual: &FootPose) {
        let error = (expected.position - actual.position).norm();
        assert!(error < 1e-9, "position error {error}: {expected:?} vs {actual:?}");
        assert!(
            (expected.pitch - actual.pitch).abs() < 1e-9,
            "{expected:?} vs {actual:?}"
        );
        assert!(
            (expected.roll - actual.roll).abs() < 1e-9,
            "{expected:?} vs {actual:?}"
        );
    }

    proptest! {
        #[test]
        fn forward_of_inverse_is_identity_over_the_workspace(
            x in -0.08..0.08f64,
            y in -0.06..0.06f64,
            z in -0.33..-0.22f64,
            pitch in -0.3..0.3f64,
            roll in -0.2..0.2f64,
            left in proptest::bool::ANY,
        ) {
            let side = if left { Side::Left } else { Side::Right };
            let lateral = if left { y + NAO_LEG.hip_offset_y } else { y - NAO_LEG.hip_offset_y };
            let pose = FootPose { position: Vector3::new(x, lateral, z), pitch, roll, yaw: 0.0 };
            match inverse(&NAO_LEG, side, &pose) {
                Ok(leg) => {
                    assert_pose_close(&pose, &forward(&NAO_LEG, side, &leg));
                    prop_assert!(check_limits(side, &leg).is_ok());
                }
                Err(KinematicsError::OutOfReach { distance, minimum, maximum, .. }) => {
                    prop_assert!(distance > maximum || distance < minimum);
                }
                Err(KinematicsError::JointLimit { value, minimum, maximum, .. }) => {
                    prop_assert!(value < minimum || value > maximum);
                }
                Err(other) => prop_assert!(false, "unexpected {other}"),
            }
        }

        #[test]
        fn inverse_of_forward_recovers_the_joints(left_leg in leg_strategy(Side::Left), right_leg in leg_strategy(Side::Right)) {
            for (side, leg) in [(Side::Left, left_leg), (Side::Right, right_leg)] {
                let pose = forward(&NAO_LEG, side, &leg);
                let solved = inverse(&NAO_LEG, side, &pose);
                let solved = match solved {
                    Ok(solved) => solved,
                    // The ankle of a random configuration can be above the hip; nothing to recover then.
                    Err(KinematicsError::AnkleAboveHip { .. }) => continue,
                    Err(other) => { prop_assert!(false, "{other}"); continue; }
                };
                for (expected, actual) in leg.to_array().iter().zip(solved.to_array()) {
                    prop_assert!((expected - actual).abs() < 1e-7, "{leg:?} vs {solved:?}");
                }
            }
        }
    }

    #[test]
    fn straight_legs_put_the_soles_under_the_hips() {
        let pose = forward(&NAO_LEG, Side::Left, &Leg::splat(0.0));
        let expected_z = -(NAO_LEG.hip_offset_z + NAO_LEG.thigh + NAO_LEG.tibia + NAO_LEG.foot_height);
        assert!((pose.position - Vector3::new(0.0, 0.05, expected_z)).norm() < 1e-12);
        let bent = Leg {
            hip_pitch: -0.4,
            knee_pitch: 0.8,
            ankle_pitch: -0.4,
            ..Leg::splat(0.0)
        };
        let pose = forward(&NAO_LEG, Side::Right, &bent);
        // A symmetric crouch keeps the sole flat and, the tibia being 2.9 mm longer, nearly under the hip.
        let expected_x = (NAO_LEG.thigh - NAO_LEG.tibia) * 0.4f64.sin();
        assert!(
            (pose.position.x - expected_x).abs() < 1e-12 && pose.pitch.abs() < 1e-12,
            "{pose:?}"
        );
        assert!((pose.position.y + 0.05).abs() < 1e-12);
    }

    #[test]
    fn unreachable_and_invalid_poses_are_refused() {
        let far = FootPose {
            position: Vector3::new(0.0, 0.05, -0.5),
            pitch: 0.0,
            roll: 0.0,
            yaw: 0.0,
        };
        let error = inverse(&NAO_LEG, Side::Left, &far);
        assert!(
            matches!(error, Err(KinematicsError::OutOfReach { .. })),
            "{error:?}"
        );
        let message = error.map(|_| ()).unwrap_err().to_string();
        assert!(
            message.contains("Left") && message.contains("0.2029"),
            "{message}"
        );
        let above = FootPose {
            position: Vector3::new(0.0, 0.05, -0.05),
            ..far
        };
        assert!(matches!(
            inverse(&NAO_LEG, Side::Left, &above),
            Err(KinematicsError::AnkleAboveHip { .. })
        ));
        let nan = FootPose {
            pitch: f64::NAN,
            ..far
        };
        assert!(matches!(
            inverse(&NAO_LEG, Side::Left, &nan),
            Err(KinematicsError::NotFinite { .. })
        ));
        // Far inwards needs more hip roll than the left hip's −21.74° allows.
        let crossed = FootPose {
            position: Vector3::new(0.0, -0.06, -0.27),
            pitch: 0.0,
            roll: 0.0,
            yaw: 0.0,
        };
        let error = inverse(&NAO_LEG, Side::Left, &crossed);
        assert!(
            matches!(
                error,
                Err(KinematicsError::JointLimit {
                    joint: "hip_roll",
                    ..
                })
            ),
            "{error:?}"
        );
    }
}
