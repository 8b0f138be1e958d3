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
