//! The TDSM paper's pendulum-function (cycloid) trajectories, eq. (1) and (2), turned into foot poses in the
//! waist frame.
//!
//! Over one half cycle of length T, with u = t/T:
//! - the swing foot moves as x = α₁/π·(2πu − sin 2πu), z = h₁/π·(1 − cos 2πu) (eq. 1);
//! - the waist moves as x = α₂/π·(2πu − sin 2πu), y = h₂/π·(1 − cos 2πu) (eq. 2), swaying towards the
//!   stance foot.
//!
//! The left foot swings in the first half of a period and the right foot in the second: the feet differ only
//! in timing. For the walk to repeat, the waist must advance as far per half cycle as the footprints do, so
//! α₁ = 2α₂ (Table 2: 40 mm and 20 mm); [`super::validate`] enforces it. The stance foot therefore runs from α₂
//! ahead of the waist to α₂ behind it, and the swing foot the other way. The gait's time is continuous, so
//! the body cycle (12 ms) and the paper's sample time (0.1 s) need not divide each other.

use nalgebra::{Matrix3, Vector3};
use protocol::{GaitParameters, Side};

use super::kinematics::{FootPose, LegDimensions};

/// The two sole targets at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootTargets {
    /// Left sole.
    pub left: FootPose,
    /// Right sole.
    pub right: FootPose,
}

/// The cycloid's advance, 0 at u = 0 and 2 at u = 1, with zero velocity at both ends.
pub fn cycloid_advance(u: f64) -> f64 {
    let angle = std::f64::consts::TAU * u;
    (angle - angle.sin()) / std::f64::consts::PI
}

/// The cycloid's rise, 0 at both ends and 2/π at u = 0.5.
pub fn cycloid_rise(u: f64) -> f64 {
    (1.0 - (std::f64::consts::TAU * u).cos()) / std::f64::consts::PI
}

/// The half cycle T in seconds.
pub fn half_period(parameters: &GaitParameters) -> f64 {
    f64::from(parameters.half_period_samples) * parameters.sample_time
}

/// Which foot swings at `time_in_period`, and how far through its half cycle it is (0..1).
pub fn swing_at(parameters: &GaitParameters, time_in_period: f64) -> (Side, f64) {
    let half = half_period(parameters);
    let time = time_in_period.rem_euclid(2.0 * half);
    if time < half {
        (Side::Left, time / half)
    } else {
        (Side::Right, (time - half) / half)
    }
}

/// The sole targets at `time_in_period` seconds into a walk period.
pub fn foot_targets(
    parameters: &GaitParameters,
    dimensions: &LegDimensions,
    time_in_period: f64,
) -> FootTargets {
    let (swing_side, u) = swing_at(parameters, time_in_period);
    let advance = cycloid_advance(u);
    let waist_advance = parameters.waist_advance;
    let swing_x = -waist_advance + (parameters.step_half_length - waist_advance) * advance;
    let stance_x = waist_advance - waist_advance * advance;
    let lift = parameters.step_height * cycloid_rise(u);
    // Sway towards the stance foot: left is +Y, so a right stance sways to −Y.
    let sway = match swing_side {
        Side::Left => -1.0,
        Side::Right => 1.0,
    } * parameters.waist_sway
        * cycloid_rise(u);
    let sole_height = -(dimensions.hip_offset_z + parameters.hip_height + dimensions.foot_height);
    let lateral = parameters.foot_lateral_offset;
    let (left_x, left_z, right_x, right_z) = match swing_side {
        Side::Left => (swing_x, sole_height + lift, stance_x, sole_height),
        Side::Right => (stance_x, sole_height, swing_x, sole_height + lift),
    };
    let level_left = Vector3::new(left_x, lateral - sway, left_z);
    let level_right = Vector3::new(right_x, -lateral - sway, right_z);
    // The torso leans forward by torso_pitch, so the level frame is seen rotated back from the waist.
    let (sin, cos) = parameters.torso_pitch.sin_cos();
    let waist_from_level = Matrix3::new(cos, 0.0, -sin, 0.0, 1.0, 0.0, sin, 0.0, cos);
    let pose = |level: Vector3<f64>| FootPose {
        position: waist_from_level * level,
        pitch: -parameters.torso_pitch,
        roll: 0.0,
        yaw: 0.0,
    };
    FootTargets {
        left: pose(level_left),
        right: pose(level_right),
    }
}

/// The sole targets of standing still with a gait's posture: feet side by side under the hips' line.
pub fn standing_targets(parameters: &GaitParameters, dimensions: &LegDimensions) -> FootTargets {
    let still = GaitParameters {
        step_half_length: 0.0,
        step_height: 0.0,
        waist_advance: 0.0,
        waist_sway: 0.0,
        ..*parameters
    };
    foot_targets(&still, dimensions, 0.0)
}

#[cfg(test)]
mod tests {
    use super::super::kinematics::NAO_LEG;
    use super::super::parameters::paper_parameters;
    use super::*;

    #[test]
    fn pendulum_functions_follow_equations_one_and_two() {
        assert!(cycloid_advance(0.0).abs() < 1e-15);
        assert!((cycloid_advance(1.0) - 2.0).abs() < 1e-12);
        assert!((cycloid_advance(0.5) - 1.0).abs() < 1e-12);
        assert!((cycloid_rise(0.5) - 2.0 / std::f64::consts::PI).abs() < 1e-12);
        assert!(cycloid_rise(1.0).abs() < 1e-12);
        // x(t) = α/π·(2πt/T − sin 2πt/T) at t = T/4 with α = 40 mm.
        let expected = 0.040 / std::f64::consts::PI * (std::f64::consts::FRAC_PI_2 - 1.0);
        assert!((0.040 * cycloid_advance(0.25) - expected).abs() < 1e-15);
    }

    #[test]
    fn the_feet_differ_only_in_timing_and_the_walk_repeats() {
        let parameters = paper_parameters();
        let half = half_period(&parameters);
        for step in 0..64 {
            let time = half * f64::from(step) / 64.0;
            let first = foot_targets(&parameters, &NAO_LEG, time);
            let second = foot_targets(&parameters, &NAO_LEG, time + half);
            // Half a period later the right foot does what the left did, mirrored in Y.
            let mirrored = Vector3::new(
                first.left.position.x,
                -first.left.position.y,
                first.left.position.z,
            );
            assert!((second.right.position - mirrored).norm() < 1e-12, "{time}");
        }
        let start = foot_targets(&parameters, &NAO_LEG, 0.0);
        let end = foot_targets(&parameters, &NAO_LEG, 2.0 * half - 1e-9);
        assert!((start.left.position - end.left.position).norm() < 1e-6);
        assert!((start.right.position - end.right.position).norm() < 1e-6);
        // Mid-swing the left foot is lifted by 2h₁/π and the waist has swayed 2h₂/π towards the right foot.
        let middle = foot_targets(&parameters, &NAO_LEG, half / 2.0);
        let lift = middle.left.position.z - middle.right.position.z;
        assert!((lift - 2.0 * 0.040 / std::f64::consts::PI).abs() < 1e-12);
        let sway = middle.left.position.y - parameters.foot_lateral_offset;
        assert!((sway - 2.0 * 0.065 / std::f64::consts::PI).abs() < 1e-12);
    }
}
