//! Round trip, corruption and mismatch tests of the TDSM model file, and a load of every shipped model.

use std::path::{Path, PathBuf};

use control::tdsm::synthetic::{SyntheticSettings, SyntheticWalker};
use control::tdsm::{FeatureSpec, Terrain, TrainingConfig, train};
use protocol::GaitTag;

use super::*;

fn small_file() -> TdsmModelFile {
    let spec = FeatureSpec {
        slot_count: 4,
        gait_period: Some(std::time::Duration::from_millis(1_600)),
        ..FeatureSpec::default()
    };
    let mut dataset = Dataset::new(spec).unwrap();
    let settings = SyntheticSettings {
        phase_count: 4,
        period_ns: 1_600_000_000,
        ..SyntheticSettings::default()
    };
    for (set, terrain) in Terrain::ALL.iter().enumerate() {
        let slope = match terrain {
            Terrain::Uphill => 0.07,
            Terrain::Flat => 0.0,
            Terrain::Downhill => -0.07,
        };
        let frames = SyntheticWalker::new(settings, set as u64).record(4, slope, GaitTag::Flat);
        dataset
            .add_recording(set as u32, frames.iter().map(|frame| (frame, *terrain)))
            .unwrap();
    }
    let config = TrainingConfig {
        hidden_count: 3,
        max_iterations: 3,
        ..TrainingConfig::default()
    };
    let (model, training) = train(&dataset, &config).unwrap();
    TdsmModelFile {
        model,
        conventional: None,
        training_data: TrainingData {
            hash: hash_dataset(&dataset),
            windows: dataset.windows.len() as u64,
            sources: vec!["synthetic".into()],
            split: Split::default(),
        },
        training,
        conventional_training: None,
        offline: None,
        decider: None,
    }
}

fn temporary(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("tdsm-model-{}-{name}", std::process::id()))
}

#[test]
fn round_trips_bit_for_bit() {
    let path = temporary("round-trip.json");
    let original = small_file();
    save(&path, &original).unwrap();
    let loaded = load(&path).unwrap();
    assert_eq!(loaded, original);
    let _ = std::fs::remove_file(&path);
    let _ = std::fs::remove_file(path.with_extension("json.bak"));
}

#[test]
fn corrupt_and_mismatched_files_are_refused_with_the_file_named() {
    let path = Path::new("calibration/data/tdsm_broken.json");
    let original = small_file();
    let bytes = file::to_bytes(&original).unwrap();
    let truncated = &bytes[..bytes.len() / 2];
    let error = file::parse::<TdsmModelFile>(path, truncated)
        .unwrap_err()
        .to_string();
    assert!(error.contains("tdsm_broken.json"), "{error}");

    let mut missing_phase = original.clone();
    missing_phase.model.phases.pop();
    let bytes = file::to_bytes(&missing_phase).unwrap();
    let error = file::parse::<TdsmModelFile>(path, &bytes)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("tdsm_broken.json") && error.contains("model.phases"),
        "{error}"
    );

    let mut wrong_width = original.clone();
    wrong_width.model.phases[2].normalisation.scale.pop();
    let bytes = file::to_bytes(&wrong_width).unwrap();
    let error = file::parse::<TdsmModelFile>(path, &bytes)
        .unwrap_err()
        .to_string();
    assert!(error.contains("model.phases[2].normalisation"), "{error}");

    let mut bad_hash = original;
    bad_hash.training_data.hash = "abc".into();
    let bytes = file::to_bytes(&bad_hash).unwrap();
    let error = file::parse::<TdsmModelFile>(path, &bytes)
        .unwrap_err()
        .to_string();
    assert!(error.contains("training_data.hash"), "{error}");
}

#[test]
fn the_hash_follows_the_windows() {
    let file = small_file();
    let mut dataset = Dataset::new(file.model.spec.clone()).unwrap();
    let empty = hash_dataset(&dataset);
    let settings = SyntheticSettings {
        phase_count: 4,
        period_ns: 1_600_000_000,
        ..SyntheticSettings::default()
    };
    let frames = SyntheticWalker::new(settings, 1).record(2, 0.0, GaitTag::Flat);
    dataset
        .add_recording(0, frames.iter().map(|frame| (frame, Terrain::Flat)))
        .unwrap();
    assert!(!dataset.windows.is_empty());
    assert_ne!(hash_dataset(&dataset), empty);
    assert_eq!(hash_dataset(&dataset), hash_dataset(&dataset.clone()));
}

#[test]
fn every_shipped_model_loads() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data");
    let Ok(entries) = std::fs::read_dir(&data) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with("tdsm") && name.ends_with(".json") {
            let model = load(&entry.path()).unwrap_or_else(|error| panic!("{error}"));
            assert_eq!(model.model.phases.len(), usize::from(model.model.spec.slot_count));
            // Every shipped model knows the gait period it was trained at, so loading can check it.
            assert!(model.model.spec.gait_period.is_some(), "{name}");
        }
    }
}

#[test]
fn a_stored_decider_round_trips_and_an_invalid_one_is_refused_by_field() {
    let path = Path::new("calibration/data/tdsm_decider.json");
    let mut with_decider = small_file();
    with_decider.decider = Some(control::terrain::DeciderConfig {
        evidence_threshold: 7.0,
        ..control::terrain::DeciderConfig::default()
    });
    let bytes = file::to_bytes(&with_decider).unwrap();
    assert_eq!(file::parse::<TdsmModelFile>(path, &bytes).unwrap(), with_decider);

    let mut invalid = with_decider.clone();
    invalid.decider = Some(control::terrain::DeciderConfig {
        evidence_threshold: 4.0,
        ..control::terrain::DeciderConfig::default()
    });
    let bytes = file::to_bytes(&invalid).unwrap();
    let error = file::parse::<TdsmModelFile>(path, &bytes)
        .unwrap_err()
        .to_string();
    assert!(
        error.contains("tdsm_decider.json") && error.contains("decider"),
        "{error}"
    );
}

/// The shipped ordinary (0.8 s) model's decider, fed the way the station feeds it: a push's confident
/// wrong stretch does not switch, a sustained change does, and the walk's own angular rates pass the gate.
/// The figures are development measurements (docs/experiments/terrain-decider-delay.md): after a push the
/// wrong slots on flat ground lasted up to 0.5 s (ten 50 ms slots at the cap), and the calm walk's slot
/// peaks are about 1 rad/s (90th percentile 1.22–1.33 rad/s), above the paper timing's 0.5 rad/s gate.
#[test]
fn the_shipped_ordinary_decider_outlasts_a_push_and_lets_the_walk_s_own_rates_through() {
    use control::tdsm::{Classification, PerTerrain};
    use control::terrain::TerrainDecider;

    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/tdsm_model_ordinary.json");
    let file = load(&path).unwrap_or_else(|error| panic!("{error}"));
    let decider = file.decider.expect("the ordinary model carries its decider");
    let slot = file
        .model
        .spec
        .slot_duration()
        .expect("the ordinary model knows its period");
    assert_eq!(slot, std::time::Duration::from_millis(50));
    let sure = |terrain| Classification {
        probabilities: PerTerrain::from_fn(|t| if t == terrain { 0.999_999 } else { 0.000_000_5 }),
    };
    let (calm, walk, push) = (0.3, 1.3, 2.0);

    let decider_of = || TerrainDecider::new(decider.in_slots(Some(slot))).unwrap();
    // Half a second of confident wrong slots at the walk's own rates, then flat again: no switch.
    let mut shaken = decider_of();
    for _ in 0..10 {
        assert_eq!(shaken.observe_gated(&sure(Terrain::Downhill), walk), None);
    }
    for _ in 0..40 {
        assert_eq!(shaken.observe_gated(&sure(Terrain::Flat), calm), None);
    }
    assert_eq!(shaken.switches(), 0);
    // A slope: the decision follows within 0.6 s of confident slots at the walk's own rates.
    let mut sloped = decider_of();
    let switched_at = (1..=40).find(|_| sloped.observe_gated(&sure(Terrain::Uphill), walk).is_some());
    assert_eq!(switched_at, Some(12));
    // A slot shaken harder than the walk ever is adds nothing.
    let mut pushed = decider_of();
    for _ in 0..40 {
        assert_eq!(pushed.observe_gated(&sure(Terrain::Uphill), push), None);
    }
    assert_eq!(pushed.disturbed(), 40);
}
