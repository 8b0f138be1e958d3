//! Tests of the walk-cycle files: every shipped file loads, the shipped flat cycle still matches the
//! shipped flat gait, and broken files are refused.

use std::time::Duration;

use control::walk::ExtractionSettings;
use protocol::GaitTag;

use super::record::record_gait;
use super::*;
use crate::file::{parse, save};
use crate::gait_database::{GaitDatabase, shipped_path};

fn shipped_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(shipped_directory())
        .unwrap()
        .map(|entry| entry.unwrap().path())
        .filter(|path| path.extension().is_some_and(|extension| extension == "json"))
        .collect();
    files.sort();
    files
}

fn record_flat() -> WalkCycleFile {
    let database = GaitDatabase::load(&shipped_path()).unwrap();
    let flat = database.for_tag(GaitTag::Flat).unwrap();
    record_gait(
        GaitTag::Flat,
        flat.parameters,
        Duration::from_secs(30),
        Duration::from_millis(12),
        2,
        &ExtractionSettings::default(),
    )
    .unwrap()
}

#[test]
fn every_shipped_walk_cycle_loads() {
    let files = shipped_files();
    assert!(!files.is_empty());
    for path in files {
        let file = WalkCycleFile::load(&path).unwrap();
        assert!(file.cycles_used >= 3, "{}", path.display());
    }
}

#[test]
fn the_shipped_flat_cycle_matches_the_shipped_flat_gait() {
    let shipped = WalkCycleFile::load(&shipped_directory().join("flat.json")).unwrap();
    let fresh = record_flat();
    assert_eq!(shipped.cycle.mean.len(), fresh.cycle.mean.len());
    assert!((shipped.cycle.sample_time - fresh.cycle.sample_time).abs() < 1e-6);
    for (old, new) in shipped.cycle.mean.iter().zip(&fresh.cycle.mean) {
        for (a, b) in old.to_array().iter().zip(new.to_array()) {
            assert!(
                (a - b).abs() < 1e-4,
                "regenerate with the ignored test regenerate_shipped_walk_cycles"
            );
        }
    }
}

/// `cargo test -p calibration -- --ignored regenerate_shipped_walk_cycles` rewrites the shipped cycle after
/// the flat gait changes.
#[test]
#[ignore]
fn regenerate_shipped_walk_cycles() {
    save(&shipped_directory().join("flat.json"), &record_flat()).unwrap();
    let _ = std::fs::remove_file(shipped_directory().join("flat.json.bak"));
}

#[test]
fn broken_walk_cycles_are_refused_with_the_field_named() {
    let path = shipped_directory().join("flat.json");
    let text = std::fs::read_to_string(&path).unwrap();
    let broken = text.replacen("\"cycles_used\": ", "\"cycles_used\": 0, \"was\": ", 1);
    assert!(parse::<WalkCycleFile>(&path, broken.as_bytes()).is_err());
    let mut file = WalkCycleFile::load(&path).unwrap();
    file.cycle.mean[3].left.knee_pitch = 5.0;
    let (field, _) = file.validate().unwrap_err();
    assert_eq!(field, "cycle.mean[3].left.knee_pitch");
}
