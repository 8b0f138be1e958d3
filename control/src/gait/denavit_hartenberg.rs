//! The Denavit-Hartenberg (D-H) model of the NAO leg from the sole to the waist (the TDSM paper's Table 1),
//! used to check the closed-form kinematics in [`super::kinematics`].
//!
//! Each row is the standard transform `Rot_z(θ)·Trans_z(d)·Trans_x(a)·Rot_x(α)`. Read that way, the paper's
//! Table 1 puts its last two twists (90°, −90°) one row late, which would give the hip two pitch axes; the
//! table here moves them up a row, the only reading that yields the NAO's roll-pitch-pitch-pitch-roll leg.
//! The paper's table also stops at the hip column (no `HipOffsetY`), so the lateral hip offset is added as a
//! fixed transform by [`sole_in_waist`]. Link lengths are the V5/V6 figures of [`nao::NAO_LEG`] (tibia
//! 102.9 mm, foot 45.19 mm) rather than the paper's V3.2 figures.

use nalgebra::{Matrix3, Matrix4, Vector3};
use protocol::{Leg, Side};

use super::kinematics::{LegDimensions, hip_position};

/// One D-H row. `theta` is added to the joint variable of that row (if any).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DenavitHartenbergRow {
    /// Fixed rotation about the previous z axis, rad.
    pub theta: f64,
    /// Offset along the previous z axis, m.
    pub d: f64,
    /// Length along the new x axis, m.
    pub a: f64,
    /// Twist about the new x axis, rad.
    pub alpha: f64,
}

/// The seven rows from sole to waist: foot, ankle roll, ankle pitch, knee, hip pitch, hip roll, waist.
pub fn table(dimensions: &LegDimensions) -> [DenavitHartenbergRow; 7] {
    let quarter = std::f64::consts::FRAC_PI_2;
    let row = |a: f64, alpha: f64| DenavitHartenbergRow {
        theta: 0.0,
        d: 0.0,
        a,
        alpha,
    };
    [
        row(dimensions.foot_height, 0.0),
        row(0.0, -quarter),
        row(dimensions.tibia, 0.0),
        row(dimensions.thigh, 0.0),
        row(0.0, quarter),
        row(0.0, -quarter),
        row(dimensions.hip_offset_z, 0.0),
    ]
}

fn transform(row: &DenavitHartenbergRow, joint: f64) -> Matrix4<f64> {
    let (sin_theta, cos_theta) = (row.theta + joint).sin_cos();
    let (sin_alpha, cos_alpha) = row.alpha.sin_cos();
    Matrix4::new(
        cos_theta,
        -sin_theta * cos_alpha,
        sin_theta * sin_alpha,
        row.a * cos_theta,
        sin_theta,
        cos_theta * cos_alpha,
        -cos_theta * sin_alpha,
        row.a * sin_theta,
        0.0,
        sin_alpha,
        cos_alpha,
        row.d,
        0.0,
        0.0,
        0.0,
        1.0,
    )
}

/// The D-H joint variables for a leg: the chain runs from the foot up, so the roll joints turn the other way.
fn joint_variables(leg: &Leg<f64>) -> [f64; 7] {
    [
        0.0,
        -leg.ankle_roll,
        leg.ankle_pitch,
        leg.knee_pitch,
        leg.hip_pitch,
        -leg.hip_roll,
        0.0,
    ]
}

/// The product of the rows: maps coordinates in the last D-H frame (above the hip joint) into the sole frame.
pub fn chain(dimensions: &LegDimensions, leg: &Leg<f64>) -> Matrix4<f64> {
    table(dimensions)
        .iter()
        .zip(joint_variables(leg))
        .fold(Matrix4::identity(), |product, (row, joint)| {
            product * transform(row, joint)
        })
}

/// The sole's position and unit normal in the waist frame, computed through the D-H chain.
pub fn sole_in_waist(dimensions: &LegDimensions, side: Side, leg: &Leg<f64>) -> (Vector3<f64>, Vector3<f64>) {
    // Sole frame axes at zero joints, in waist axes: x up, y right, z forward.
    let sole_axes = Matrix3::new(0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 1.0, 0.0, 0.0);
    let at_zero = chain(dimensions, &Leg::splat(0.0));
    let waist_from_last = sole_axes * at_zero.fixed_view::<3, 3>(0, 0);
    let last_origin = hip_position(dimensions, side) + Vector3::new(0.0, 0.0, dimensions.hip_offset_z);
    let sole_from_last = chain(dimensions, leg);
    let rotation = sole_from_last.fixed_view::<3, 3>(0, 0).into_owned();
    let translation: Vector3<f64> = sole_from_last.fixed_view::<3, 1>(0, 3).into_owned();
    // Invert the chain: the sole origin and its up axis (x) seen from the last frame.
    let sole_in_last = -(rotation.transpose() * translation);
    let up_in_last = rotation.transpose().column(0).into_owned();
    let position = last_origin + waist_from_last * sole_in_last;
    let normal = waist_from_last * up_in_last;
    (position, normal)
}

#[cfg(test)]
mod tests {
    use super::super::kinematics::{NAO_LEG, forward};
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn denavit_hartenberg_chain_matches_the_closed_form(
            hip_roll in -0.35..0.35f64,
            hip_pitch in -1.2..0.4f64,
            knee_pitch in 0.0..2.0f64,
            ankle_pitch in -1.0..0.8f64,
            ankle_roll in -0.35..0.35f64,
            left in proptest::bool::ANY,
        ) {
            let side = if left { Side::Left } else { Side::Right };
            let leg = Leg { hip_roll, hip_pitch, knee_pitch, ankle_pitch, ankle_roll };
            let (position, normal) = sole_in_waist(&NAO_LEG, side, &leg);
            let closed_form = forward(&NAO_LEG, side, &leg);
            prop_assert!((position - closed_form.position).norm() < 1e-12, "{position:?} vs {closed_form:?}");
            prop_assert!((normal - closed_form.normal()).norm() < 1e-12, "{normal:?} vs {closed_form:?}");
        }
    }
}
