//! Tests of policy learning on synthetic demonstrations whose true correction law is known.

use protocol::{CorrectionPolicy, HipCorrection, Imu, Vector3};

use super::*;

/// A deterministic pseudo-random sequence in [-1, 1), so the tests need no random crate.
fn jitter(index: u64) -> f32 {
    let mut x = index.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03;
    x ^= x >> 31;
    x = x.wrapping_mul(0xBF58_476D_1CE4_E5B9);
    x ^= x >> 29;
    ((x >> 40) as f32 / (1u64 << 23) as f32) - 1.0
}

/// Samples where the demonstrator answered accelerometer X with roll −0.01·x and accelerometer Y with
/// pitch +0.02·y, plus ±`noise` of uniform noise.
fn synthetic(count: u64, noise: f32) -> Vec<DemonstrationSample> {
    (0..count)
        .map(|index| {
            let x = 5.0 * jitter(index);
            let y = 3.0 * jitter(index + 1_000_000);
            let roll = -0.01 * x + noise * jitter(index + 2_000_000);
            let pitch = 0.02 * y + noise * jitter(index + 3_000_000);
            DemonstrationSample {
                imu: Imu {
                    accelerometer: Vector3::new(x, y, -9.8),
                    ..Imu::default()
                },
                correction: HipCorrection {
                    left_roll: roll,
                    left_pitch: pitch,
                    right_roll: roll,
                    right_pitch: pitch,
                },
            }
        })
        .collect()
}

fn binned_terms(policy: &CorrectionPolicy) -> &protocol::HipTerms<protocol::BinnedTerm> {
    match policy {
        CorrectionPolicy::Binned { terms, .. } => terms,
        other => panic!("expected a binned policy, got {other:?}"),
    }
}

#[test]
fn recovers_the_demonstrated_law_where_there_is_data() {
    let samples = synthetic(20_000, 0.01);
    let learned = learn(&samples, &LearningConfig::default()).unwrap();
    assert_eq!(learned.samples_used, 20_000);
    assert_eq!(learned.corrections_clamped, 0);
    let terms = binned_terms(&learned.policy);
    assert_eq!(terms.left_roll.correction.len(), PAPER_BIN_COUNT);
    for x in [-4.0_f32, -2.0, 0.0, 1.5, 3.5] {
        let got = lookup(&terms.left_roll, x);
        assert!((got - (-0.01 * x)).abs() < 0.004, "roll at {x}: {got}");
    }
    for y in [-2.5_f32, 0.0, 2.5] {
        let got = lookup(&terms.right_pitch, y);
        assert!((got - 0.02 * y).abs() < 0.004, "pitch at {y}: {got}");
    }
    // Uniform noise of ±0.01 has variance 0.01² / 3.
    let fit = &learned.fits.left_roll;
    let busy = fit.bins.iter().filter(|bin| bin.count > 50).collect::<Vec<_>>();
    assert!(!busy.is_empty());
    for bin in busy {
        assert!(
            (bin.variance - 0.0001 / 3.0).abs() < 0.00002,
            "variance {}",
            bin.variance
        );
    }
}

#[test]
fn far_from_data_the_table_is_zero_and_never_jumps() {
    let samples = synthetic(5_000, 0.02);
    let learned = learn(&samples, &LearningConfig::default()).unwrap();
    let terms = binned_terms(&learned.policy);
    // The data covers |x| ≤ 5 m/s²; 15 m/s² is far outside it.
    assert_eq!(lookup(&terms.left_roll, 15.0), 0.0);
    assert_eq!(lookup(&terms.left_roll, -15.0), 0.0);
    for fit in [&learned.fits.left_roll, &learned.fits.right_pitch] {
        assert!(fit.largest_step < 0.005, "step {}", fit.largest_step);
        assert!(fit.populated_bins > 30 && fit.populated_bins < 100);
    }
}

#[test]
fn clamps_and_counts_corrections_beyond_the_bound() {
    let mut samples = synthetic(2_000, 0.0);
    for sample in samples.iter_mut().take(100) {
        sample.correction.left_roll = 0.4;
        sample.correction.right_pitch = f32::NAN;
    }
    let learned = learn(&samples, &LearningConfig::default()).unwrap();
    assert_eq!(learned.corrections_clamped, 100);
    assert_eq!(learned.values_rejected, 100);
    let terms = binned_terms(&learned.policy);
    assert!(
        terms
            .left_roll
            .correction
            .iter()
            .all(|value| value.abs() <= PAPER_GAMMA)
    );
}

#[test]
fn the_selection_and_configuration_are_checked() {
    let mut samples = synthetic(100, 0.0);
    for sample in &mut samples {
        sample.correction = HipCorrection::default();
    }
    let config = LearningConfig {
        selection: SampleSelection::CorrectedOnly,
        ..LearningConfig::default()
    };
    assert_eq!(
        learn(&samples, &config),
        Err(LearnError::NoSamples { skipped: 100 })
    );
    let even = LearningConfig {
        smoothing_bins: 4,
        ..LearningConfig::default()
    };
    let message = learn(&samples, &even).unwrap_err().to_string();
    assert!(message.contains("smoothing_bins"), "{message}");
    let wide = LearningConfig {
        correction_bound: 2.0,
        ..LearningConfig::default()
    };
    assert!(
        learn(&samples, &wide)
            .unwrap_err()
            .to_string()
            .contains("correction_bound")
    );
}

#[test]
fn a_learned_policy_is_valid_and_evaluates_with_the_learned_sign() {
    let samples = synthetic(10_000, 0.005);
    let config = LearningConfig {
        interval: 2,
        ..LearningConfig::default()
    };
    let learned = learn(&samples, &config).unwrap();
    assert_eq!(validate(&learned.policy), Ok(()));
    let imu = Imu {
        accelerometer: Vector3::new(3.0, -2.0, -9.8),
        ..Imu::default()
    };
    let correction = evaluate(&learned.policy, &imu, 4);
    assert!(
        correction.left_roll < -0.02 && correction.right_pitch < -0.03,
        "{correction:?}"
    );
    assert_eq!(evaluate(&learned.policy, &imu, 5), HipCorrection::default());
}
