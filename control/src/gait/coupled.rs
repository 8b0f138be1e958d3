//! Kinematics through the NAO's shared HipYawPitch joint: how a foot turns about its normal, which is what
//! a walk needs to turn.
//!
//! The NAO has one HipYawPitch motor for both legs. Its axis lies in the torso's y-z plane, 45° between y
//! and z, and mirrors between the legs: `(0, 1/√2, −1/√2)` for the left leg and `(0, 1/√2, 1/√2)` for the
//! right (as in `nao::urdf` and the simulator). With that joint the leg has six joints, so a complete sole
//! pose (position, normal and [`FootPose::yaw`]) has one solution with the knee bent forward:
//! [`inverse_with_yaw`] finds it in closed form. Both hip and ankle are pairs of intersecting axes, so
//! the ankle's two joints follow from where the hip is seen from the foot, the knee from the hip-ankle
//! distance, and the hip's three rotations from a Z-X-Y decomposition once the 45° tilt is taken out.
//!
//! The other leg shares the angle, so it cannot also choose its yaw: [`inverse_with_hip`] reaches a sole
//! position and normal with a given HipYawPitch and lets the five other joints compensate, and its yaw
//! follows (mirrored legs with mirrored targets get mirrored yaws, which the gait arranges).
//! [`inverse_pair`] solves the two legs that way, as real NAO walks do: the swing foot's pose decides the
//! shared angle, the stance leg is solved with it.

use nalgebra::{Matrix3, Vector3};
use nao::joint_limits::JOINT_LIMITS;
use protocol::{Leg, LegJoints, Side};

use super::kinematics::{
    FootPose, KinematicsError, LegDimensions, check_limits, hip_position, inverse, rotation_x, rotation_y,
    rotation_z,
};

/// The rotation of the leg's pelvis by HipYawPitch `angle` (rad) about its 45° axis, in the waist frame.
///
/// The left axis `(0, 1, −1)/√2` is `R_x(π/4)` applied to `−Z`, the right one `(0, 1, 1)/√2` is `R_x(−π/4)`
/// applied to `+Z`, so the rotation is a yaw conjugated by that tilt.
pub fn hip_yaw_pitch_rotation(side: Side, angle: f64) -> Matrix3<f64> {
    let quarter = std::f64::consts::FRAC_PI_4;
    match side {
        Side::Left => rotation_x(quarter) * rotation_z(-angle) * rotation_x(-quarter),
        Side::Right => rotation_x(-quarter) * rotation_z(angle) * rotation_x(quarter),
    }
}

/// The sole's orientation for a leg configuration, HipYawPitch included.
pub fn foot_orientation_with_hip(side: Side, hip_yaw_pitch: f64, leg: &Leg<f64>) -> Matrix3<f64> {
    hip_yaw_pitch_rotation(side, hip_yaw_pitch)
        * rotation_x(leg.hip_roll)
        * rotation_y(leg.hip_pitch + leg.knee_pitch + leg.ankle_pitch)
        * rotation_x(leg.ankle_roll)
}

/// The sole's orientation in the torso frame from measured joint positions (a sensor frame's `position`):
/// what the IMU-based estimates (`crate::tdsm::loaded_sole_tilt`, `crate::imu_calibration`) turn against
/// gravity.
pub fn measured_foot_orientation(position: &protocol::Joints<f32>, side: Side) -> Matrix3<f64> {
    let leg = Leg::from_array((*position.legs.side(side)).to_array().map(f64::from));
    foot_orientation_with_hip(side, f64::from(position.hip_yaw_pitch), &leg)
}

/// Forward kinematics with HipYawPitch: the full sole pose (yaw included) of a leg configuration.
pub fn forward_with_hip(
    dimensions: &LegDimensions,
    side: Side,
    hip_yaw_pitch: f64,
    leg: &Leg<f64>,
) -> FootPose {
    let down = |length: f64| Vector3::new(0.0, 0.0, -length);
    let pelvis = hip_yaw_pitch_rotation(side, hip_yaw_pitch);
    let thigh = pelvis * rotation_x(leg.hip_roll) * rotation_y(leg.hip_pitch);
    let shank = thigh * rotation_y(leg.knee_pitch);
    let foot = shank * rotation_y(leg.ankle_pitch) * rotation_x(leg.ankle_roll);
    let position = hip_position(dimensions, side)
        + thigh * down(dimensions.thigh)
        + shank * down(dimensions.tibia)
        + foot * down(dimensions.foot_height);
    FootPose::from_orientation(position, &foot)
}

/// The same angle in (−π, π].
fn wrap(angle: f64) -> f64 {
    let wrapped = angle.rem_euclid(std::f64::consts::TAU);
    if wrapped > std::f64::consts::PI {
        wrapped - std::f64::consts::TAU
    } else {
        wrapped
    }
}

/// Fails if `hip_yaw_pitch` is outside its joint limit.
pub fn check_hip_yaw_pitch(side: Side, hip_yaw_pitch: f64) -> Result<(), KinematicsError> {
    let range = JOINT_LIMITS.hip_yaw_pitch;
    let (minimum, maximum) = (f64::from(range.min), f64::from(range.max));
    if (minimum..=maximum).contains(&hip_yaw_pitch) {
        Ok(())
    } else {
        Err(KinematicsError::JointLimit {
            side,
            joint: "hip_yaw_pitch",
            value: hip_yaw_pitch,
            minimum,
            maximum,
        })
    }
}

/// Inverse kinematics of the six-joint leg: the HipYawPitch angle and the five other joints that put the
/// sole exactly at `pose` (position, normal and yaw), every joint checked against its limit. The knee is
/// bent forward (knee pitch ≥ 0), which makes the solution unique.
pub fn inverse_with_yaw(
    dimensions: &LegDimensions,
    side: Side,
    pose: &FootPose,
) -> Result<(f64, Leg<f64>), KinematicsError> {
    if !pose.is_finite() {
        return Err(KinematicsError::NotFinite { side, pose: *pose });
    }
    let foot = pose.orientation();
    let ankle = pose.position + foot.column(2) * dimensions.foot_height;
    let hip = hip_position(dimensions, side);
    if (ankle - hip).z >= 0.0 {
        return Err(KinematicsError::AnkleAboveHip {
            side,
            height: (ankle - hip).z,
        });
    }
    // The hip seen from the ankle, in the foot's axes: R_x(−ankle roll)·R_y(−ankle pitch)·(thigh and tibia).
    let hip_from_ankle = foot.transpose() * (hip - ankle);
    // The foot tilted so far that the hip is not above the ankle in the foot's own frame: the ankle roll
    // would flip to its other branch.
    if hip_from_ankle.z <= 0.0 {
        return Err(KinematicsError::AnkleAboveHip {
            side,
            height: -hip_from_ankle.z,
        });
    }
    let distance = hip_from_ankle.norm();
    let (thigh, tibia) = (dimensions.thigh, dimensions.tibia);
    let (minimum, maximum) = ((thigh - tibia).abs(), thigh + tibia);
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
    let ankle_roll = hip_from_ankle.y.atan2(hip_from_ankle.z);
    let in_ankle_plane = rotation_x(ankle_roll) * hip_from_ankle;
    // The same vector with the ankle pitch at zero: tibia up, then the thigh bent back by the knee.
    let (unrotated_x, unrotated_z) = (-thigh * knee_pitch.sin(), tibia + thigh * knee_pitch.cos());
    let ankle_pitch = wrap(unrotated_x.atan2(unrotated_z) - in_ankle_plane.x.atan2(in_ankle_plane.z));
    // What the hip's three joints must do: pelvis·R_x(hip roll)·R_y(hip pitch).
    let hip_rotation = foot * rotation_x(-ankle_roll) * rotation_y(-(knee_pitch + ankle_pitch));
    let quarter = std::f64::consts::FRAC_PI_4;
    // Untilted, the hip is R_z(α)·R_x(β)·R_y(γ) with α = ∓HipYawPitch and β = hip roll ∓ π/4.
    let untilted = match side {
        Side::Left => rotation_x(-quarter) * hip_rotation,
        Side::Right => rotation_x(quarter) * hip_rotation,
    };
    let beta = untilted[(2, 1)].clamp(-1.0, 1.0).asin();
    let gamma = (-untilted[(2, 0)]).atan2(untilted[(2, 2)]);
    let alpha = (-untilted[(0, 1)]).atan2(untilted[(1, 1)]);
    let (hip_yaw_pitch, hip_roll) = match side {
        Side::Left => (-alpha, beta + quarter),
        Side::Right => (alpha, beta - quarter),
    };
    let leg = Leg {
        hip_roll,
        hip_pitch: gamma,
        knee_pitch,
        ankle_pitch,
        ankle_roll,
    };
    check_hip_yaw_pitch(side, hip_yaw_pitch)?;
    check_limits(side, &leg)?;
    Ok((hip_yaw_pitch, leg))
}

/// Inverse kinematics with a given HipYawPitch (the other leg chose it): the five joints that put the sole
/// at `pose`'s position with `pose`'s normal. The yaw about the normal follows from the shared angle;
/// `pose.yaw` is ignored.
pub fn inverse_with_hip(
    dimensions: &LegDimensions,
    side: Side,
    hip_yaw_pitch: f64,
    pose: &FootPose,
) -> Result<Leg<f64>, KinematicsError> {
    if !pose.is_finite() || !hip_yaw_pitch.is_finite() {
        return Err(KinematicsError::NotFinite { side, pose: *pose });
    }
    check_hip_yaw_pitch(side, hip_yaw_pitch)?;
    // In the pelvis's frame the leg is the five-joint chain that `inverse` solves.
    let pelvis = hip_yaw_pitch_rotation(side, hip_yaw_pitch);
    let hip = hip_position(dimensions, side);
    let position = hip + pelvis.transpose() * (pose.position - hip);
    let unyawed = FootPose::from_orientation(position, &(pelvis.transpose() * pose.orientation()));
    inverse(dimensions, side, &unyawed)
}

/// Both legs with the one shared HipYawPitch: `swing`'s sole reaches its full pose (yaw included), which
/// decides the angle, and the other leg reaches its position and normal with it. Returns the angle and
/// the ten other joints.
pub fn inverse_pair(
    dimensions: &LegDimensions,
    swing: Side,
    left: &FootPose,
    right: &FootPose,
) -> Result<(f64, LegJoints<f64>), KinematicsError> {
    match swing {
        Side::Left => {
            let (hip_yaw_pitch, left_leg) = inverse_with_yaw(dimensions, Side::Left, left)?;
            let right_leg = inverse_with_hip(dimensions, Side::Right, hip_yaw_pitch, right)?;
            Ok((
                hip_yaw_pitch,
                LegJoints {
                    left: left_leg,
                    right: right_leg,
                },
            ))
        }
        Side::Right => {
            let (hip_yaw_pitch, right_leg) = inverse_with_yaw(dimensions, Side::Right, right)?;
            let left_leg = inverse_with_hip(dimensions, Side::Left, hip_yaw_pitch, left)?;
            Ok((
                hip_yaw_pitch,
                LegJoints {
                    left: left_leg,
                    right: right_leg,
                },
            ))
        }
    }
}

#[cfg(test)]
mod tests;
