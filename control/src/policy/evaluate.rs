//! Evaluating a policy on one smoothed IMU reading: the body of the paper's Algorithm 1.

use protocol::{BinnedTerm, CorrectionPolicy, FootPlacement, HipCorrection, Imu, LinearTerm, PolicyInput};

/// The hip correction `policy` asks for on body cycle `cycle`, given the smoothed IMU reading.
///
/// Per Algorithm 1 the correction is applied only when `cycle` is a multiple of the policy's interval and is
/// zero on every other cycle. Any joint whose input or result is not finite gets zero, and a policy with
/// interval 0 (which [`super::validate`] refuses) never corrects, so bad data degrades to open-loop instead
/// of reaching the joints. Allocation-free.
pub fn evaluate(policy: &CorrectionPolicy, imu: &Imu, cycle: u64) -> HipCorrection {
    match policy {
        CorrectionPolicy::OpenLoop => HipCorrection::default(),
        CorrectionPolicy::Linear { terms, interval } | CorrectionPolicy::Stepping { terms, interval, .. } => {
            if !is_correction_cycle(*interval, cycle) {
                return HipCorrection::default();
            }
            HipCorrection {
                left_roll: linear(&terms.left_roll, imu),
                left_pitch: linear(&terms.left_pitch, imu),
                right_roll: linear(&terms.right_roll, imu),
                right_pitch: linear(&terms.right_pitch, imu),
            }
        }
        CorrectionPolicy::Binned { terms, interval } => {
            if !is_correction_cycle(*interval, cycle) {
                return HipCorrection::default();
            }
            HipCorrection {
                left_roll: binned(&terms.left_roll, imu),
                left_pitch: binned(&terms.left_pitch, imu),
                right_roll: binned(&terms.right_roll, imu),
                right_pitch: binned(&terms.right_pitch, imu),
            }
        }
    }
}

/// The landing-point displacement `policy` asks for on body cycle `cycle`, before the agent's bounds
/// (`control::walk::placement`). Zero for policies without foot placement, on cycles Algorithm 1 skips,
/// and for any non-finite input or result. Allocation-free.
pub fn evaluate_feet(policy: &CorrectionPolicy, imu: &Imu, cycle: u64) -> FootPlacement {
    match policy {
        CorrectionPolicy::Stepping { feet, interval, .. } if is_correction_cycle(*interval, cycle) => {
            let sum =
                |terms: &[LinearTerm; 2]| finite_or_zero(linear(&terms[0], imu) + linear(&terms[1], imu));
            FootPlacement {
                forward: sum(&feet.forward),
                left: sum(&feet.left),
            }
        }
        _ => FootPlacement::ZERO,
    }
}

/// The reading of one policy input, in its SI unit (rad for angles, m/s² for the accelerometer, rad/s for the gyroscope).
pub fn input_value(input: PolicyInput, imu: &Imu) -> f32 {
    match input {
        PolicyInput::TorsoRoll => imu.angles.roll,
        PolicyInput::TorsoPitch => imu.angles.pitch,
        PolicyInput::AccelerometerX => imu.accelerometer.x,
        PolicyInput::AccelerometerY => imu.accelerometer.y,
        PolicyInput::AccelerometerZ => imu.accelerometer.z,
        PolicyInput::GyroscopeX => imu.gyroscope.x,
        PolicyInput::GyroscopeY => imu.gyroscope.y,
    }
}

fn is_correction_cycle(interval: u32, cycle: u64) -> bool {
    interval != 0 && cycle.is_multiple_of(u64::from(interval))
}

fn finite_or_zero(value: f32) -> f32 {
    if value.is_finite() { value } else { 0.0 }
}

fn linear(term: &LinearTerm, imu: &Imu) -> f32 {
    let input = input_value(term.input, imu);
    if !input.is_finite() {
        return 0.0;
    }
    finite_or_zero(term.gain * input + term.offset)
}

fn binned(term: &BinnedTerm, imu: &Imu) -> f32 {
    finite_or_zero(lookup(term, input_value(term.input, imu)))
}

/// The table's correction at sensor value `value`, interpolated linearly between bin centres.
///
/// Interpolating rather than taking the bin's value means the correction changes continuously as the
/// reading crosses a bin edge, which is the paper's point about avoiding jerky corrections. Values beyond the
/// table hold the end bins (the accelerometer saturates there anyway). A non-finite value, an empty table or
/// an empty range gives 0.
pub fn lookup(term: &BinnedTerm, value: f32) -> f32 {
    let bins = term.correction.len();
    let width = term.maximum - term.minimum;
    if bins == 0 || !value.is_finite() || !width.is_finite() || width <= 0.0 {
        return 0.0;
    }
    let last = bins - 1;
    // Position in bin units, with 0.0 at the centre of the first bin.
    let position = (value - term.minimum) / width * bins as f32 - 0.5;
    if position <= 0.0 {
        return term.correction[0];
    }
    if position >= last as f32 {
        return term.correction[last];
    }
    let lower = position.floor();
    let index = lower as usize;
    let fraction = position - lower;
    let (below, above) = (term.correction[index], term.correction[(index + 1).min(last)]);
    below + (above - below) * fraction
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::{HipTerms, TorsoAngles};

    fn tilted(roll: f32, pitch: f32) -> Imu {
        Imu {
            angles: TorsoAngles { roll, pitch },
            ..Imu::default()
        }
    }

    fn linear_policy(interval: u32) -> CorrectionPolicy {
        let term = |input, gain| LinearTerm {
            input,
            gain,
            offset: 0.01,
        };
        CorrectionPolicy::Linear {
            terms: HipTerms {
                left_roll: term(PolicyInput::TorsoRoll, -0.5),
                left_pitch: term(PolicyInput::TorsoPitch, -0.25),
                right_roll: term(PolicyInput::TorsoRoll, -0.5),
                right_pitch: term(PolicyInput::TorsoPitch, -0.25),
            },
            interval,
        }
    }

    #[test]
    fn linear_is_gain_times_input_plus_offset_on_interval_cycles() {
        let policy = linear_policy(3);
        let imu = tilted(0.2, -0.4);
        let correction = evaluate(&policy, &imu, 6);
        assert!((correction.left_roll - (-0.1 + 0.01)).abs() < 1e-6);
        assert!((correction.right_pitch - (0.1 + 0.01)).abs() < 1e-6);
        assert_eq!(evaluate(&policy, &imu, 7), HipCorrection::default());
        assert_eq!(evaluate(&policy, &imu, 8), HipCorrection::default());
        assert_ne!(evaluate(&policy, &imu, 9), HipCorrection::default());
    }

    #[test]
    fn gyroscope_inputs_read_the_angular_rate() {
        let mut imu = tilted(0.2, -0.4);
        imu.gyroscope = protocol::Vector3::new(0.3, -0.7, 5.0);
        assert_eq!(input_value(PolicyInput::GyroscopeX, &imu), 0.3);
        assert_eq!(input_value(PolicyInput::GyroscopeY, &imu), -0.7);
    }

    #[test]
    fn bad_inputs_and_intervals_give_zero() {
        let imu = tilted(f32::NAN, 0.1);
        let correction = evaluate(&linear_policy(1), &imu, 0);
        assert_eq!(correction.left_roll, 0.0);
        assert!(correction.left_pitch != 0.0);
        assert_eq!(
            evaluate(&linear_policy(0), &tilted(0.1, 0.1), 0),
            HipCorrection::default()
        );
        assert_eq!(
            evaluate(&CorrectionPolicy::OpenLoop, &tilted(0.3, 0.3), 0),
            HipCorrection::default()
        );
    }

    #[test]
    fn stepping_adds_two_terms_per_foot_axis_and_keeps_its_hip_terms() {
        let CorrectionPolicy::Linear { terms, interval } = linear_policy(1) else {
            unreachable!()
        };
        let term = |input, gain, offset| LinearTerm { input, gain, offset };
        let policy = CorrectionPolicy::Stepping {
            terms,
            feet: protocol::FootTerms {
                forward: [
                    term(PolicyInput::TorsoPitch, 0.3, 0.0),
                    term(PolicyInput::GyroscopeY, 0.05, 0.001),
                ],
                left: [
                    term(PolicyInput::TorsoRoll, -0.2, 0.0),
                    term(PolicyInput::GyroscopeX, 0.0, 0.0),
                ],
            },
            interval,
        };
        let mut imu = tilted(0.1, -0.2);
        imu.gyroscope = protocol::Vector3::new(0.0, -1.0, 0.0);
        let feet = evaluate_feet(&policy, &imu, 0);
        // 0.3 · −0.2 + 0.05 · −1.0 + 0.001 = −0.109 m forward; −0.2 · 0.1 = −0.02 m left.
        assert!((feet.forward + 0.109).abs() < 1e-6, "{}", feet.forward);
        assert!((feet.left + 0.02).abs() < 1e-6, "{}", feet.left);
        assert_eq!(evaluate(&policy, &imu, 0), evaluate(&linear_policy(1), &imu, 0));
        assert_eq!(evaluate_feet(&linear_policy(1), &imu, 0), FootPlacement::ZERO);
        imu.gyroscope.y = f32::NAN;
        assert!((evaluate_feet(&policy, &imu, 0).forward + 0.06).abs() < 1e-6);
    }

    #[test]
    fn lookup_interpolates_between_bin_centres_and_holds_the_ends() {
        let term = BinnedTerm {
            input: PolicyInput::AccelerometerX,
            minimum: -2.0,
            maximum: 2.0,
            correction: vec![0.0, 1.0, 2.0, 3.0],
        };
        // Bin centres are at -1.5, -0.5, 0.5, 1.5.
        assert_eq!(lookup(&term, -0.5), 1.0);
        assert!((lookup(&term, 0.0) - 1.5).abs() < 1e-6);
        assert_eq!(lookup(&term, -5.0), 0.0);
        assert_eq!(lookup(&term, 1.9), 3.0);
        assert_eq!(lookup(&term, f32::NAN), 0.0);
        let empty = BinnedTerm {
            correction: vec![],
            ..term.clone()
        };
        assert_eq!(lookup(&empty, 0.0), 0.0);
        let inverted = BinnedTerm {
            minimum: 2.0,
            maximum: -2.0,
            ..term
        };
        assert_eq!(lookup(&inverted, 0.0), 0.0);
    }
}
