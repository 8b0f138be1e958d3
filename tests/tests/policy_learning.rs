//! Cross-crate checks of the correction-policy path: the shipped policy files load, a policy learned from
//! the scripted demonstrator survives its file round trip and answers tilt the way the demonstrator did,
//! and broken policy files are refused with the file and field named.

use std::path::{Path, PathBuf};
use std::time::Duration;

use calibration::file;
use calibration::policy::{HandTunedPolicy, LearnedPolicyFile, load_policy, parse_policy};
use control::demonstrator::{Demonstrator, DemonstratorConfig};
use control::policy::{DemonstrationSample, LearningConfig, evaluate, learn, tilt_pairing};
use control::smoothing::ImuSmoother;
use protocol::{CorrectionPolicy, HipCorrection, Imu, TorsoAngles, Vector3};

const GRAVITY: f32 = 9.80665;
const GAMMA: f32 = 0.1;

fn workspace() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// A torso swaying slowly in roll and pitch, with the accelerometer reading the tilt as gravity
/// (LoLA sign: Z ≈ −g upright, X = g·sin pitch, Y = −g·sin roll).
fn swaying(step: u64) -> Imu {
    let time = step as f32 * 0.012;
    let roll = 0.12 * (0.7 * time).sin();
    let pitch = 0.10 * (0.45 * time + 1.0).sin();
    Imu {
        accelerometer: Vector3::new(
            GRAVITY * pitch.sin(),
            -GRAVITY * roll.sin(),
            -GRAVITY * roll.cos() * pitch.cos(),
        ),
        gyroscope: Vector3::default(),
        angles: TorsoAngles { roll, pitch },
    }
}

/// Ten minutes of the scripted demonstrator answering the sway through the pad mapping (hip = −γ·handle), at the 83 Hz body rate, with the IMU
/// smoothed as the agent smooths it.
fn demonstration(mut demonstrator: Demonstrator) -> Vec<DemonstrationSample> {
    let mut smoother = ImuSmoother::default();
    (0..50_000)
        .map(|step| {
            let raw = swaying(step);
            let handles = demonstrator.observe(Duration::from_millis(12 * step), &raw);
            DemonstrationSample {
                imu: smoother.push(&raw),
                correction: HipCorrection {
                    left_roll: -GAMMA * handles.left.roll,
                    left_pitch: -GAMMA * handles.left.pitch,
                    right_roll: -GAMMA * handles.right.roll,
                    right_pitch: -GAMMA * handles.right.pitch,
                },
            }
        })
        .collect()
}

#[test]
fn shipped_policy_files_load() {
    let path = workspace().join("calibration/data/policy_hand_tuned.json");
    let loaded = load_policy(&path).unwrap();
    assert_eq!(loaded, HandTunedPolicy::shipped().unwrap().to_policy());
    assert!(matches!(loaded, CorrectionPolicy::Linear { .. }));
    for entry in std::fs::read_dir(workspace().join("calibration/data")).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with("policy_") && name.ends_with(".json") {
            load_policy(&path).unwrap_or_else(|error| panic!("{error}"));
        }
    }
}

#[test]
fn a_policy_learned_from_the_scripted_demonstrator_corrects_like_it() {
    // Both axes answered (the default operator leaves roll alone), so all four joints have a law to learn.
    let demonstrator = DemonstratorConfig {
        roll_gain: 2.0,
        pitch_gain: 2.0,
        ..DemonstratorConfig::default()
    };
    let samples = demonstration(Demonstrator::new(demonstrator).unwrap());
    let config = LearningConfig {
        pairing: tilt_pairing(),
        ..LearningConfig::default()
    };
    let learned = learn(&samples, &config).unwrap();
    let policy_file = LearnedPolicyFile {
        source: "synthetic sway".into(),
        config,
        learned,
    };
    let directory = std::env::temp_dir().join(format!("policy-learning-{}", std::process::id()));
    let path = directory.join("learned.json");
    file::save(&path, &policy_file).unwrap();
    let policy = load_policy(&path).unwrap();
    std::fs::remove_dir_all(&directory).unwrap();
    assert_eq!(policy, policy_file.learned.policy);

    // Leaning forward and to the right by 0.08 rad: the demonstrator answered with positive hip pitch and
    // roll (turning the torso back upright) of about γ·gain·(0.08 − dead zone); the learned table must agree in sign and rough size.
    let expected = GAMMA * demonstrator.pitch_gain * (0.08 - demonstrator.dead_zone);
    let mut smoother = ImuSmoother::default();
    let leaning = Imu {
        accelerometer: Vector3::new(GRAVITY * 0.08_f32.sin(), -GRAVITY * 0.08_f32.sin(), -GRAVITY),
        angles: TorsoAngles {
            roll: 0.08,
            pitch: 0.08,
        },
        ..Imu::default()
    };
    let mut correction = HipCorrection::default();
    for _ in 0..5 {
        correction = evaluate(&policy, &smoother.push(&leaning), 0);
    }
    for value in [
        correction.left_roll,
        correction.left_pitch,
        correction.right_roll,
        correction.right_pitch,
    ] {
        assert!(value > 0.0, "{correction:?}");
        // The 250 ms delay smears the law, so only the rough size is checked.
        assert!(
            value.abs() > 0.3 * expected && value.abs() < 2.0 * expected,
            "{correction:?} vs {expected}"
        );
    }
    // Upright, the table asks for (almost) nothing.
    let upright = Imu {
        accelerometer: Vector3::new(0.0, 0.0, -GRAVITY),
        ..Imu::default()
    };
    let mut smoother = ImuSmoother::default();
    let mut rest = HipCorrection::default();
    for _ in 0..5 {
        rest = evaluate(&policy, &smoother.push(&upright), 0);
    }
    assert!(
        rest.left_roll.abs() < 0.3 * expected && rest.right_pitch.abs() < 0.3 * expected,
        "{rest:?}"
    );
}

#[test]
fn broken_policy_files_are_refused_with_file_and_field() {
    let path = Path::new("calibration/data/policy_broken.json");
    let wrong_version = br#"{"kind":"learned_policy","version":7,"content":{}}"#;
    let message = parse_policy(path, wrong_version).unwrap_err().to_string();
    assert!(
        message.contains("policy_broken.json") && message.contains("version"),
        "{message}"
    );
    let wrong_kind = br#"{"kind":"pad_calibration","version":1,"content":{"pads":{}}}"#;
    let message = parse_policy(path, wrong_kind).unwrap_err().to_string();
    assert!(message.contains("pad_calibration"), "{message}");
    let shipped =
        std::fs::read_to_string(workspace().join("calibration/data/policy_hand_tuned.json")).unwrap();
    let nan_offset = shipped.replacen("\"offset\": 0.0", "\"offset\": 9.0", 1);
    let message = parse_policy(path, nan_offset.as_bytes()).unwrap_err().to_string();
    assert!(message.contains("terms.left_roll.offset"), "{message}");
    assert!(parse_policy(path, b"not json").is_err());
}
