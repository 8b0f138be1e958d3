//! Walk-cycle playback: a recorded cycle looped at its recorded timing, interpolated linearly between
//! samples so that any body-cycle length works, and the validation a cycle passes before it is played.

use protocol::limits::JOINT_LIMITS;
use protocol::{LegJoints, WalkCycle};

/// A walk cycle that must not be played, with the field and the reason.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("walk cycle field `{field}` {problem}")]
pub struct CycleError {
    /// The field, as a dotted path (`mean[3].left.knee_pitch`).
    pub field: String,
    /// What is wrong with its value.
    pub problem: String,
}

const JOINT_NAMES: [&str; 10] = [
    "left.hip_roll",
    "left.hip_pitch",
    "left.knee_pitch",
    "left.ankle_pitch",
    "left.ankle_roll",
    "right.hip_roll",
    "right.hip_pitch",
    "right.knee_pitch",
    "right.ankle_pitch",
    "right.ankle_roll",
];

/// Longest cycle accepted, in samples: ten minutes at 83 Hz, far beyond any walk.
pub const MAXIMUM_SAMPLES: usize = 50_000;

/// Check a cycle's shape, timing and values (finite, within the joint limits, variance ≥ 0).
pub fn validate_cycle(cycle: &WalkCycle) -> Result<(), CycleError> {
    let error = |field: String, problem: String| Err(CycleError { field, problem });
    if !(cycle.sample_time.is_finite() && cycle.sample_time > 0.0 && cycle.sample_time <= 1.0) {
        return error(
            "sample_time".into(),
            format!("is {}, expected 0..=1 s and not 0", cycle.sample_time),
        );
    }
    if cycle.mean.len() < 2 || cycle.mean.len() > MAXIMUM_SAMPLES {
        return error(
            "mean".into(),
            format!("has {} samples, expected 2..={MAXIMUM_SAMPLES}", cycle.mean.len()),
        );
    }
    if cycle.variance.len() != cycle.mean.len() {
        return error(
            "variance".into(),
            format!(
                "has {} samples but `mean` has {}",
                cycle.variance.len(),
                cycle.mean.len()
            ),
        );
    }
    if cycle_duration(cycle) < 0.1 {
        return error(
            "sample_time".into(),
            format!(
                "gives a {:.3} s cycle, expected at least 0.1 s",
                cycle_duration(cycle)
            ),
        );
    }
    if cycle.phase_count == 0 {
        return error("phase_count".into(), "is 0, expected at least 1".into());
    }
    let limits = JOINT_LIMITS.legs.to_array();
    for (index, sample) in cycle.mean.iter().enumerate() {
        for ((name, range), value) in JOINT_NAMES.iter().zip(limits).zip(sample.to_array()) {
            if !range.contains(value) {
                return error(
                    format!("mean[{index}].{name}"),
                    format!("is {value}, outside the joint limit {}..{}", range.min, range.max),
                );
            }
        }
    }
    for (index, sample) in cycle.variance.iter().enumerate() {
        for (name, value) in JOINT_NAMES.iter().zip(sample.to_array()) {
            if !(value.is_finite() && value >= 0.0) {
                return error(
                    format!("variance[{index}].{name}"),
                    format!("is {value}, expected finite and ≥ 0"),
                );
            }
        }
    }
    Ok(())
}

/// The length of one loop of the cycle, in seconds.
pub fn cycle_duration(cycle: &WalkCycle) -> f64 {
    cycle.mean.len() as f64 * cycle.sample_time
}

/// The cycle's command at `time` seconds after the start of a loop (wrapping), interpolated between the
/// neighbouring samples; the last sample blends back into the first.
pub fn sample_cycle(cycle: &WalkCycle, time: f64) -> LegJoints<f64> {
    let count = cycle.mean.len();
    if count == 0 || !(cycle.sample_time.is_finite() && cycle.sample_time > 0.0) || !time.is_finite() {
        return LegJoints::splat(0.0);
    }
    let position = (time / cycle.sample_time).rem_euclid(count as f64);
    let lower = (position.floor() as usize).min(count - 1);
    let upper = (lower + 1) % count;
    let weight = (position - lower as f64).clamp(0.0, 1.0);
    let (a, b) = (cycle.mean[lower], cycle.mean[upper]);
    a.zip_with(b, |first, second| {
        f64::from(first) + weight * (f64::from(second) - f64::from(first))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(count: usize) -> WalkCycle {
        WalkCycle {
            sample_time: 0.02,
            mean: (0..count)
                .map(|index| LegJoints::splat(0.005 * index as f32))
                .collect(),
            variance: vec![LegJoints::splat(0.0); count],
            phase_count: 32,
        }
    }

    #[test]
    fn playback_interpolates_and_loops() {
        let cycle = ramp(50);
        validate_cycle(&cycle).unwrap();
        assert!((cycle_duration(&cycle) - 1.0).abs() < 1e-12);
        assert!((sample_cycle(&cycle, 0.03).left.knee_pitch - 0.0075).abs() < 1e-6);
        // Between the last sample (0.245) and the first (0.0).
        assert!((sample_cycle(&cycle, 0.99).left.knee_pitch - 0.1225).abs() < 1e-6);
        assert!((sample_cycle(&cycle, 1.03).left.knee_pitch - 0.0075).abs() < 1e-6);
    }

    #[test]
    fn bad_cycles_are_refused_with_the_field_named() {
        let mut cycle = ramp(50);
        cycle.mean[7].right.knee_pitch = f32::NAN;
        let error = validate_cycle(&cycle).unwrap_err();
        assert_eq!(error.field, "mean[7].right.knee_pitch");
        let mut cycle = ramp(50);
        cycle.variance.pop();
        assert_eq!(validate_cycle(&cycle).unwrap_err().field, "variance");
        let mut cycle = ramp(50);
        cycle.sample_time = f64::NAN;
        assert!(
            validate_cycle(&cycle)
                .unwrap_err()
                .to_string()
                .contains("sample_time")
        );
        let mut cycle = ramp(50);
        cycle.mean[0].left.hip_pitch = 1.0;
        assert!(validate_cycle(&cycle).is_err());
        assert_eq!(sample_cycle(&ramp(0), 1.0), LegJoints::splat(0.0));
    }
}
