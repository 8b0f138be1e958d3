//! Tests of the scripted demonstrator's reaction model.

use std::time::Duration;

use protocol::{Imu, TorsoAngles};

use super::*;

fn leaning(roll: f32, pitch: f32) -> Imu {
    Imu {
        angles: TorsoAngles { roll, pitch },
        ..Imu::default()
    }
}

fn quiet() -> DemonstratorConfig {
    DemonstratorConfig {
        roll_gain: 2.0,
        pitch_gain: 3.0,
        noise: 0.0,
        hand_time_constant: Duration::ZERO,
        ..DemonstratorConfig::default()
    }
}

fn at(milliseconds: u64) -> Duration {
    Duration::from_millis(milliseconds)
}

#[test]
fn answers_a_tilt_against_it_after_the_reaction_delay() {
    let mut demonstrator = Demonstrator::new(quiet()).unwrap();
    // Upright until 1 s, then leaning forward and to the right by 0.1 rad.
    for step in 0..=100 {
        let tilts = demonstrator.observe(at(step * 10), &leaning(0.0, 0.0));
        assert_eq!(tilts, HandleTilts::default());
    }
    let mut first_reaction = None;
    for step in 101..=200 {
        let tilts = demonstrator.observe(at(step * 10), &leaning(0.1, 0.1));
        if first_reaction.is_none() && tilts.left.pitch != 0.0 {
            first_reaction = Some(step * 10);
        }
    }
    // The tilt appeared at 1010 ms; the delay is 250 ms.
    assert_eq!(first_reaction, Some(1260));
    let tilts = demonstrator.observe(at(2010), &leaning(0.1, 0.1));
    for handle in [tilts.left, tilts.right] {
        assert!((handle.pitch - -3.0 * (0.1 - 0.01)).abs() < 1e-5, "{handle:?}");
        assert!((handle.roll - -2.0 * (0.1 - 0.01)).abs() < 1e-5, "{handle:?}");
    }
}

#[test]
fn ignores_small_tilts_and_saturates_large_ones() {
    let mut demonstrator = Demonstrator::new(quiet()).unwrap();
    for step in 0..50 {
        demonstrator.observe(at(step * 10), &leaning(0.005, -0.8));
    }
    let tilts = demonstrator.observe(at(500), &leaning(0.005, -0.8));
    assert_eq!(tilts.left.roll, 0.0);
    assert_eq!(tilts.right.pitch, 1.0);
}

#[test]
fn noise_is_seeded_and_bounded() {
    let noisy = DemonstratorConfig {
        seed: 42,
        noise: 0.05,
        ..DemonstratorConfig::default()
    };
    let run = |config| {
        let mut demonstrator = Demonstrator::new(config).unwrap();
        (0..300)
            .map(|step| demonstrator.observe(at(step * 12), &leaning(0.05, -0.05)))
            .collect::<Vec<_>>()
    };
    let first = run(noisy);
    assert_eq!(first, run(noisy));
    assert_ne!(first, run(DemonstratorConfig { seed: 43, ..noisy }));
    assert!(
        first
            .iter()
            .all(|tilts| tilts.left.roll.abs() <= 1.0 && tilts.right.pitch.abs() <= 1.0)
    );
}

#[test]
fn bad_readings_and_parameters_are_refused() {
    let mut demonstrator = Demonstrator::new(quiet()).unwrap();
    for step in 0..40 {
        demonstrator.observe(at(step * 10), &leaning(f32::NAN, f32::INFINITY));
    }
    assert_eq!(
        demonstrator.observe(at(400), &leaning(0.0, 0.0)),
        HandleTilts::default()
    );
    let bad = DemonstratorConfig {
        pitch_gain: f32::NAN,
        ..DemonstratorConfig::default()
    };
    assert!(
        Demonstrator::new(bad)
            .unwrap_err()
            .to_string()
            .contains("`pitch_gain`")
    );
    let negative = DemonstratorConfig {
        roll_gain: -1.0,
        ..DemonstratorConfig::default()
    };
    assert!(
        Demonstrator::new(negative)
            .unwrap_err()
            .to_string()
            .contains("`roll_gain`")
    );
}

#[test]
fn the_default_operator_answers_pitch_and_leaves_roll_alone() {
    let mut demonstrator = Demonstrator::new(DemonstratorConfig {
        noise: 0.0,
        hand_time_constant: Duration::ZERO,
        ..DemonstratorConfig::default()
    })
    .unwrap();
    for step in 0..50 {
        demonstrator.observe(at(step * 10), &leaning(0.05, 0.05));
    }
    let tilts = demonstrator.observe(at(500), &leaning(0.05, 0.05));
    assert_eq!(tilts.left.roll, 0.0);
    assert!(
        (tilts.left.pitch - -PITCH_GAIN * (0.05 - 0.01)).abs() < 1e-5,
        "{tilts:?}"
    );
}

#[test]
fn a_slow_perception_sees_the_lean_and_not_the_wobble() {
    let config = DemonstratorConfig {
        perception_time_constant: Duration::from_millis(400),
        reaction_delay: Duration::ZERO,
        dead_zone: 0.0,
        ..quiet()
    };
    let mut demonstrator = Demonstrator::new(config).unwrap();
    // A 0.1 rad wobble at 2.5 Hz around a lean of 0.05 rad, seen for 4 s.
    let mut largest = 0.0_f32;
    for step in 0..400 {
        let time = step as f32 * 0.01;
        let wobble = 0.1 * (std::f32::consts::TAU * 2.5 * time).sin();
        let tilts = demonstrator.observe(at(step * 10), &leaning(0.0, 0.05 + wobble));
        if step >= 300 {
            largest = largest.max(tilts.left.pitch.abs());
        }
    }
    // Seen raw the answer would swing up to 3·0.15 = 0.45; through the low-pass it stays near 3·0.05.
    assert!(largest > 0.1 && largest < 0.25, "{largest}");
}

#[test]
fn a_real_lean_is_pushed_harder_than_the_wobble() {
    let config = DemonstratorConfig {
        push_threshold: 0.1,
        push_gain: 10.0,
        reaction_delay: Duration::ZERO,
        ..quiet()
    };
    let answer_to = |pitch: f32| {
        let mut demonstrator = Demonstrator::new(config).unwrap();
        demonstrator.observe(at(0), &leaning(0.0, pitch));
        demonstrator.observe(at(10), &leaning(0.0, pitch)).left.pitch
    };
    // Inside the threshold only the proportional part: 3·(0.05 − 0.01).
    assert!((answer_to(0.05) - -0.12).abs() < 1e-5);
    // Beyond it the push adds 10·(0.12 − 0.1) = 0.2 to 3·0.11 = 0.33.
    assert!((answer_to(-0.12) - 0.53).abs() < 1e-5, "{}", answer_to(-0.12));
    let bad = DemonstratorConfig {
        push_gain: -1.0,
        ..DemonstratorConfig::default()
    };
    assert!(
        Demonstrator::new(bad)
            .unwrap_err()
            .to_string()
            .contains("`push_gain`")
    );
}

#[test]
fn the_pitch_rate_is_answered_with_the_same_delay() {
    let config = DemonstratorConfig {
        pitch_gain: 0.0,
        pitch_rate_gain: 0.5,
        ..quiet()
    };
    let mut demonstrator = Demonstrator::new(config).unwrap();
    let mut toppling = leaning(0.0, 0.0);
    toppling.gyroscope.y = 0.4;
    let mut first_reaction = None;
    for step in 0..=50 {
        let imu = if step >= 10 { toppling } else { leaning(0.0, 0.0) };
        let tilts = demonstrator.observe(at(step * 10), &imu);
        if first_reaction.is_none() && tilts.left.pitch != 0.0 {
            first_reaction = Some((step * 10, tilts.left.pitch));
        }
    }
    let (time, pitch) = first_reaction.unwrap();
    assert_eq!(time, 350);
    assert!((pitch - -0.2).abs() < 1e-5, "{pitch}");
    toppling.gyroscope.y = f32::NAN;
    demonstrator.observe(at(600), &toppling);
    let rate_lost = demonstrator.observe(at(900), &toppling);
    assert_eq!(rate_lost.left.pitch, 0.0);
}
