//! Replay of a lockstep log through the core: zero divergences with equal code and configuration, and
//! divergences as soon as the core would decide differently.
#![allow(clippy::unwrap_used)] // Test helpers fail the test loudly, like the tests themselves.

use std::time::Duration;

use station::lockstep::walk::{NoCorrection, WalkPlan, run_walk};
use station::lockstep::{LockstepConfig, LockstepRecorder};
use station::setup::{WalkChoice, station_config};

fn record(path: &std::path::Path, seed: u64) {
    let station = station_config(&WalkChoice::Gait).unwrap();
    let sim = sim::SimConfig {
        seed,
        ..sim::SimConfig::default()
    };
    let config = LockstepConfig {
        sim,
        executor: Default::default(),
        station,
    };
    let session = logs::SessionInfo::new("lockstep", "sim").with_seed(seed);
    let recorder = LockstepRecorder::create(path, &session, &config.station).unwrap();
    run_walk(
        config,
        &WalkPlan::for_duration(Duration::from_secs(4)),
        Some(recorder),
        &mut NoCorrection,
    )
    .unwrap();
}

#[test]
fn replay_of_a_lockstep_log_has_no_divergence_and_detects_a_changed_core() {
    let directory = std::env::temp_dir().join(format!("station-replay-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    let path = directory.join("run.mcap");
    record(&path, 3);
    let report = station::replay::verify(&path).unwrap();
    assert!(report.steps > 300, "{report:?}");
    assert_eq!(report.divergences, 0, "{report:?}");
    assert_eq!(report.unmatched, 0, "{report:?}");

    let mut changed = station_config(&WalkChoice::Gait).unwrap();
    changed.correction_period = Duration::from_millis(30);
    let report = station::replay::verify_with(&path, Some(changed)).unwrap();
    assert!(report.divergences > 0, "{report:?}");
    assert!(report.first_divergence.is_some());
    std::fs::remove_dir_all(directory).unwrap();
}
