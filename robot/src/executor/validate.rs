//! Checks on walk programs and policies before the executor accepts them, so that a bad upload is refused
//! with a reason instead of reaching the joints.

use protocol::{GaitParameters, WalkCycle, WalkProgram};

/// Why a walk program was refused; the message names the field and its value.
pub fn check_program(program: &WalkProgram) -> Result<(), String> {
    match program {
        WalkProgram::Stand | WalkProgram::Sit => Ok(()),
        WalkProgram::Gait { parameters, .. } => check_gait(parameters),
        WalkProgram::Playback(cycle) => check_cycle(cycle),
    }
}

/// Every gait parameter finite, and the timing positive.
pub fn check_gait(parameters: &GaitParameters) -> Result<(), String> {
    let fields = [
        ("step_half_length", parameters.step_half_length),
        ("step_height", parameters.step_height),
        ("foot_lateral_offset", parameters.foot_lateral_offset),
        ("waist_advance", parameters.waist_advance),
        ("waist_sway", parameters.waist_sway),
        ("sample_time", parameters.sample_time),
        ("hip_height", parameters.hip_height),
        ("torso_pitch", parameters.torso_pitch),
        ("ankle_pitch_offset", parameters.ankle_pitch_offset),
    ];
    if let Some((name, value)) = fields.iter().find(|(_, value)| !value.is_finite()) {
        return Err(format!("gait parameter {name} is {value}"));
    }
    if parameters.sample_time <= 0.0 {
        return Err(format!(
            "gait parameter sample_time is {}, not positive",
            parameters.sample_time
        ));
    }
    if parameters.half_period_samples == 0 {
        return Err("gait parameter half_period_samples is 0".to_owned());
    }
    Ok(())
}

fn check_cycle(cycle: &WalkCycle) -> Result<(), String> {
    if cycle.mean.is_empty() {
        return Err("walk cycle has no samples".to_owned());
    }
    if !(cycle.sample_time.is_finite() && cycle.sample_time > 0.0) {
        return Err(format!("walk cycle sample_time is {}", cycle.sample_time));
    }
    for (index, sample) in cycle.mean.iter().enumerate() {
        if sample.to_array().iter().any(|value| !value.is_finite()) {
            return Err(format!("walk cycle sample {index} is not finite"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gait() -> GaitParameters {
        GaitParameters {
            step_half_length: 0.04,
            step_height: 0.04,
            foot_lateral_offset: 0.05,
            waist_advance: 0.02,
            waist_sway: 0.065,
            half_period_samples: 64,
            sample_time: 0.1,
            hip_height: 0.18,
            torso_pitch: 0.0,
            ankle_pitch_offset: 0.0,
            phase_count: 32,
        }
    }

    #[test]
    fn bad_gaits_are_named() {
        assert_eq!(check_gait(&gait()), Ok(()));
        let mut bad = gait();
        bad.waist_sway = f64::NAN;
        assert_eq!(
            check_gait(&bad),
            Err("gait parameter waist_sway is NaN".to_owned())
        );
        let mut bad = gait();
        bad.half_period_samples = 0;
        assert!(check_gait(&bad).is_err());
    }
}
