use super::*;
use protocol::{TorsoAngles, Vector3};

fn imu(roll_rate: f32, pitch_rate: f32, roll: f32, pitch: f32) -> Imu {
    Imu {
        accelerometer: Vector3::new(0.0, 0.0, -9.81),
        gyroscope: Vector3::new(roll_rate, pitch_rate, 0.0),
        angles: TorsoAngles { roll, pitch },
    }
}

/// A quarter into the period: the left foot swings, the right supports.
fn left_swinging() -> WalkPhase {
    crate::gait::phase_at(0, 0.25, 32)
}

/// The ankle terms alone, the SPL walks' gyroscope feedback.
fn ankles_only() -> BalanceConfig {
    BalanceConfig {
        ankle_pitch_gain: 0.1,
        ankle_roll_gain: 0.1,
        posture_pitch_gain: 0.0,
        ..BalanceConfig::default()
    }
}

fn settled(config: &BalanceConfig, reading: &Imu) -> Balancer {
    let mut balancer = Balancer::default();
    for _ in 0..500 {
        balancer.update(config, 0.012, reading);
    }
    balancer
}

#[test]
fn a_forward_pitch_rate_presses_the_support_toes_down() {
    let config = ankles_only();
    let reading = imu(0.0, 0.5, 0.0, 0.0);
    let offsets = settled(&config, &reading).offsets(&config, Some(&left_swinging()), &reading);
    assert!((offsets.right.ankle_pitch - config.ankle_pitch_gain * 0.5).abs() < 1e-6);
    assert_eq!(
        offsets.left.ankle_pitch, 0.0,
        "the swing leg gets no share by default"
    );
}

#[test]
fn the_support_leg_follows_the_phase() {
    let config = ankles_only();
    let reading = imu(0.3, 0.0, 0.0, 0.0);
    let balancer = settled(&config, &reading);
    let right_swinging = crate::gait::phase_at(0, 0.75, 32);
    let offsets = balancer.offsets(&config, Some(&right_swinging), &reading);
    assert!(offsets.left.ankle_roll > 0.0);
    assert_eq!(offsets.right.ankle_roll, 0.0);
}

#[test]
fn off_or_not_walking_adds_nothing() {
    let reading = imu(1.0, 1.0, 0.2, 0.2);
    let off = BalanceConfig::off();
    let balancer = settled(&off, &reading);
    assert_eq!(
        balancer.offsets(&off, Some(&left_swinging()), &reading),
        LegJoints::default()
    );
    let on = BalanceConfig::default();
    assert_eq!(balancer.offsets(&on, None, &reading), LegJoints::default());
}

#[test]
fn offsets_are_bounded_and_bad_readings_are_skipped() {
    let config = BalanceConfig {
        lean_gain: 10.0,
        ..BalanceConfig::default()
    };
    let mut balancer = settled(&config, &imu(50.0, -50.0, 0.0, -1.0));
    let before = balancer;
    balancer.update(&config, 0.012, &imu(f32::NAN, 0.0, 0.0, 0.0));
    balancer.update(&config, f64::NAN, &imu(0.0, 0.0, 0.0, 0.0));
    assert_eq!(balancer, before);
    let offsets = balancer.offsets(
        &config,
        Some(&left_swinging()),
        &imu(f32::INFINITY, 0.0, 0.0, 0.0),
    );
    for leg in [offsets.left, offsets.right] {
        for value in [leg.ankle_pitch, leg.ankle_roll, leg.hip_roll] {
            assert!(value.is_finite() && value.abs() <= config.max_offset + 1e-12);
        }
        assert!(leg.hip_pitch.abs() <= config.lean_limit + config.max_offset + 1e-12);
    }
}

#[test]
fn the_slow_lean_leans_forward_when_the_torso_stays_back() {
    let config = BalanceConfig {
        lean_gain: 1.0,
        posture_pitch_gain: 0.0,
        ..BalanceConfig::default()
    };
    // Torso 4° further back than the gait's lean, as on an uphill slope.
    let reading = imu(0.0, 0.0, 0.0, 0.05 - 0.07);
    let offsets = settled(&config, &reading).offsets(&config, Some(&left_swinging()), &reading);
    // A negative hip pitch flexes the hips: the torso leans forward.
    assert!((offsets.left.hip_pitch + 0.07).abs() < 1e-3 && offsets.right.hip_pitch < 0.0);
}

#[test]
fn a_torso_pitched_back_is_turned_forward_about_the_hips_with_the_feet_kept() {
    let config = BalanceConfig::default();
    let reading = imu(0.0, 0.0, 0.0, config.lean_target as f32 - 0.1);
    let offsets = settled(&config, &reading).offsets(&config, Some(&left_swinging()), &reading);
    for leg in [offsets.left, offsets.right] {
        assert!((leg.hip_pitch + config.posture_pitch_gain * 0.1).abs() < 1e-6);
        assert!((leg.ankle_pitch + leg.hip_pitch).abs() < 1e-12);
    }
}

#[test]
fn a_config_survives_json_with_missing_fields() -> Result<(), serde_json::Error> {
    let config: BalanceConfig = serde_json::from_str(r#"{"ankle_pitch_gain": 0.2}"#)?;
    assert_eq!(config.ankle_pitch_gain, 0.2);
    assert!(config.enabled);
    Ok(())
}
