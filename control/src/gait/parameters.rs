//! Gait parameter sets: the TDSM paper's Table 2, the faster default walk, and the validation every set
//! passes before it is executed (finite, in range, α₁ = 2α₂, and reachable within the joint limits over a
//! whole period).

use protocol::{GaitParameters, GaitTag, LegJoints, Side, WalkProgram};

use super::kinematics::{KinematicsError, LegDimensions, inverse};
use super::trajectory::{foot_targets, half_period, standing_targets};

/// Why a parameter set cannot be executed.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum GaitError {
    /// A field is NaN, infinite or outside its allowed range.
    #[error("gait parameter `{field}` is {value}, expected {expected}")]
    OutOfRange {
        /// The field's name in `GaitParameters`.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range, in words.
        expected: &'static str,
    },
    /// The waist would not keep up with the feet, so they would drift apart from it.
    #[error(
        "gait parameter `waist_advance` is {waist_advance} m but must be half of `step_half_length` \
         ({step_half_length} m) for the walk to repeat"
    )]
    WaistOutOfStep {
        /// α₂.
        waist_advance: f64,
        /// α₁.
        step_half_length: f64,
    },
    /// Some instant of the period cannot be reached within the joint limits.
    #[error("gait is unreachable {time:.3} s into its period: {source}")]
    Unreachable {
        /// Seconds into the period.
        time: f64,
        /// The kinematic failure.
        source: KinematicsError,
    },
}

/// The TDSM paper's Table 2: α₁ 40 mm, h₁ 40 mm, y 50 mm, α₂ 20 mm, h₂ 65 mm, T 64 samples of 0.1 s (a
/// 12.8 s period in 32 phases), with the posture of [`default_parameters`].
pub fn paper_parameters() -> GaitParameters {
    GaitParameters {
        step_half_length: 0.040,
        step_height: 0.040,
        foot_lateral_offset: 0.050,
        waist_advance: 0.020,
        waist_sway: 0.065,
        half_period_samples: 64,
        sample_time: 0.1,
        hip_height: 0.185,
        torso_pitch: 0.0,
        ankle_pitch_offset: 0.0,
        phase_count: 32,
    }
}

/// The default walk for ordinary use: the paper's stride at a 0.4 s half cycle (T = 40 samples of 10 ms),
/// with lower steps, less sway to suit the faster cadence (docs/experiments/rapier3d-prototype.md) and a slight forward lean.
/// Tuned in the lockstep simulator (docs/gait.md): it walked 60 s on flat ground and on ±4° and ±5°.
pub fn default_parameters() -> GaitParameters {
    GaitParameters {
        step_height: 0.020,
        waist_sway: 0.045,
        half_period_samples: 40,
        sample_time: 0.01,
        torso_pitch: 0.05,
        ..paper_parameters()
    }
}

/// [`default_parameters`] as the flat gait's walk program: what the simulator's examples, benchmarks and
/// tests walk when they drive the walk engine without a station.
pub fn default_flat_program() -> WalkProgram {
    WalkProgram::Gait {
        tag: GaitTag::Flat,
        parameters: default_parameters(),
    }
}

fn check(field: &'static str, value: f64, valid: bool, expected: &'static str) -> Result<(), GaitError> {
    if value.is_finite() && valid {
        Ok(())
    } else {
        Err(GaitError::OutOfRange {
            field,
            value,
            expected,
        })
    }
}

/// How many instants per period [`validate`] checks for reachability.
pub const VALIDATION_SAMPLES: u32 = 128;

/// Check that `parameters` describe a gait the leg can execute.
pub fn validate(parameters: &GaitParameters, dimensions: &LegDimensions) -> Result<(), GaitError> {
    let p = parameters;
    check(
        "step_half_length",
        p.step_half_length,
        (0.0..=0.1).contains(&p.step_half_length),
        "0..=0.1 m",
    )?;
    check(
        "step_height",
        p.step_height,
        (0.0..=0.1).contains(&p.step_height),
        "0..=0.1 m",
    )?;
    check(
        "foot_lateral_offset",
        p.foot_lateral_offset,
        (0.02..=0.12).contains(&p.foot_lateral_offset),
        "0.02..=0.12 m",
    )?;
    check(
        "waist_advance",
        p.waist_advance,
        (0.0..=0.05).contains(&p.waist_advance),
        "0..=0.05 m",
    )?;
    check(
        "waist_sway",
        p.waist_sway,
        (0.0..=0.15).contains(&p.waist_sway),
        "0..=0.15 m",
    )?;
    check(
        "half_period_samples",
        f64::from(p.half_period_samples),
        p.half_period_samples >= 1,
        "at least 1",
    )?;
    check(
        "sample_time",
        p.sample_time,
        p.sample_time > 0.0 && p.sample_time <= 1.0,
        "0..=1 s, not 0",
    )?;
    check(
        "half period",
        half_period(p),
        half_period(p) >= 0.1,
        "at least 0.1 s",
    )?;
    check(
        "hip_height",
        p.hip_height,
        (0.10..=0.2029).contains(&p.hip_height),
        "0.10..=0.2029 m",
    )?;
    check(
        "torso_pitch",
        p.torso_pitch,
        p.torso_pitch.abs() <= 0.35,
        "within ±0.35 rad",
    )?;
    check(
        "ankle_pitch_offset",
        p.ankle_pitch_offset,
        p.ankle_pitch_offset.abs() <= 0.2,
        "within ±0.2 rad",
    )?;
    check(
        "phase_count",
        f64::from(p.phase_count),
        p.phase_count >= 1,
        "at least 1",
    )?;
    if (p.step_half_length - 2.0 * p.waist_advance).abs() > 1e-6 {
        return Err(GaitError::WaistOutOfStep {
            waist_advance: p.waist_advance,
            step_half_length: p.step_half_length,
        });
    }
    let period = 2.0 * half_period(p);
    for sample in 0..VALIDATION_SAMPLES {
        let time = period * f64::from(sample) / f64::from(VALIDATION_SAMPLES);
        joints_at(p, dimensions, time).map_err(|source| GaitError::Unreachable { time, source })?;
    }
    standing_joints(p, dimensions).map_err(|source| GaitError::Unreachable { time: 0.0, source })?;
    Ok(())
}

fn solve(
    parameters: &GaitParameters,
    dimensions: &LegDimensions,
    targets: &super::trajectory::FootTargets,
) -> Result<LegJoints<f64>, KinematicsError> {
    let mut left = inverse(dimensions, Side::Left, &targets.left)?;
    let mut right = inverse(dimensions, Side::Right, &targets.right)?;
    left.ankle_pitch += parameters.ankle_pitch_offset;
    right.ankle_pitch += parameters.ankle_pitch_offset;
    super::kinematics::check_limits(Side::Left, &left)?;
    super::kinematics::check_limits(Side::Right, &right)?;
    Ok(LegJoints { left, right })
}

/// The 10 leg joints of the gait at `time_in_period` seconds into a period (HipYawPitch is 0).
pub fn joints_at(
    parameters: &GaitParameters,
    dimensions: &LegDimensions,
    time_in_period: f64,
) -> Result<LegJoints<f64>, KinematicsError> {
    solve(
        parameters,
        dimensions,
        &foot_targets(parameters, dimensions, time_in_period),
    )
}

/// The 10 leg joints of standing still in the gait's posture.
pub fn standing_joints(
    parameters: &GaitParameters,
    dimensions: &LegDimensions,
) -> Result<LegJoints<f64>, KinematicsError> {
    solve(parameters, dimensions, &standing_targets(parameters, dimensions))
}

#[cfg(test)]
mod tests {
    use super::super::kinematics::NAO_LEG;
    use super::*;

    #[test]
    fn shipped_parameter_sets_are_valid() {
        validate(&paper_parameters(), &NAO_LEG).unwrap();
        validate(&default_parameters(), &NAO_LEG).unwrap();
        assert!((paper_parameters().period_seconds() - 12.8).abs() < 1e-12);
        assert!((default_parameters().period_seconds() - 0.8).abs() < 1e-12);
    }

    #[test]
    fn bad_parameters_are_refused_with_the_field_named() {
        let nan = GaitParameters {
            step_height: f64::NAN,
            ..paper_parameters()
        };
        let message = validate(&nan, &NAO_LEG).unwrap_err().to_string();
        assert!(
            message.contains("step_height") && message.contains("NaN"),
            "{message}"
        );
        let drifting = GaitParameters {
            waist_advance: 0.03,
            ..paper_parameters()
        };
        assert!(matches!(
            validate(&drifting, &NAO_LEG),
            Err(GaitError::WaistOutOfStep { .. })
        ));
        // Straight legs leave no room to lift a foot.
        let too_tall = GaitParameters {
            hip_height: 0.2029,
            ..paper_parameters()
        };
        let error = validate(&too_tall, &NAO_LEG);
        assert!(matches!(error, Err(GaitError::Unreachable { .. })), "{error:?}");
        let zero_time = GaitParameters {
            sample_time: 0.0,
            ..paper_parameters()
        };
        assert!(validate(&zero_time, &NAO_LEG).is_err());
    }

    #[test]
    fn the_uncontrolled_foot_yaw_stays_below_a_degree() {
        for parameters in [paper_parameters(), default_parameters()] {
            let period = parameters.period_seconds();
            for step in 0..=200 {
                let legs = joints_at(&parameters, &NAO_LEG, period * f64::from(step) / 200.0).unwrap();
                for leg in [legs.left, legs.right] {
                    let foot = super::super::kinematics::foot_orientation(&leg);
                    let yaw = foot[(1, 0)].atan2(foot[(0, 0)]);
                    assert!(yaw.abs() < 1f64.to_radians(), "{yaw} at step {step}");
                }
            }
        }
    }

    #[test]
    fn every_instant_of_the_default_gaits_is_within_the_joint_limits() {
        for parameters in [paper_parameters(), default_parameters()] {
            let period = parameters.period_seconds();
            for step in 0..=1000 {
                let time = period * f64::from(step) / 1000.0;
                let legs = joints_at(&parameters, &NAO_LEG, time).unwrap();
                super::super::kinematics::check_limits(Side::Left, &legs.left).unwrap();
                super::super::kinematics::check_limits(Side::Right, &legs.right).unwrap();
            }
        }
    }
}
