//! TDSM end to end on the synthetic walker: collect labelled sets, split 5/5, train the TDSM and the
//! conventional network on the same windows, and check the evaluation layout and a floor on accuracy.

// Helpers shared by the tests fail loudly, like the tests themselves.
#![allow(clippy::unwrap_used, clippy::panic)]

use control::tdsm::synthetic::{SyntheticSettings, SyntheticWalker};
use control::tdsm::{Dataset, FeatureSpec, Split, Terrain, TrainingConfig, evaluate, train};
use protocol::GaitTag;

fn slope_of(terrain: Terrain) -> f64 {
    match terrain {
        Terrain::Uphill => 4.0_f64.to_radians(),
        Terrain::Flat => 0.0,
        Terrain::Downhill => -4.0_f64.to_radians(),
    }
}

fn collect(sets_per_terrain: u32, periods: u32, seed: u64) -> Dataset {
    let mut dataset = Dataset::new(FeatureSpec::default()).unwrap();
    let mut set = 0;
    for terrain in Terrain::ALL {
        for _ in 0..sets_per_terrain {
            let mut walker = SyntheticWalker::new(SyntheticSettings::default(), seed + u64::from(set));
            let frames = walker.record(periods, slope_of(terrain), GaitTag::Flat);
            dataset
                .add_recording(set, frames.iter().map(|frame| (frame, terrain)))
                .unwrap();
            set += 1;
        }
    }
    dataset
}

#[test]
fn tdsm_trains_and_evaluates_on_held_out_periods() {
    let dataset = collect(3, 10, 100);
    // 9 sets × 10 periods × 32 phases, less the very first phase of each set if it was incomplete.
    assert!(
        dataset.windows.len() >= 9 * 10 * 32 - 9,
        "{}",
        dataset.windows.len()
    );
    let (train_set, test_set) = dataset.split(Split::default());
    let config = TrainingConfig {
        hidden_count: 6,
        max_iterations: 20,
        ..TrainingConfig::default()
    };
    let started = std::time::Instant::now();
    let (model, report) = train(&train_set, &config).unwrap();
    let tdsm = evaluate(&model, &test_set).unwrap();
    let conventional_train = train_set.with_delays(1).unwrap();
    let (conventional, _) = train(&conventional_train, &config).unwrap();
    let conventional_result = evaluate(&conventional, &test_set.with_delays(1).unwrap()).unwrap();
    eprintln!(
        "tdsm {:.4} conventional {:.4} worst mse {:.2e} in {:?}",
        tdsm.accuracy,
        conventional_result.accuracy,
        report.worst_mse(),
        started.elapsed()
    );
    assert_eq!(report.phases.len(), 32);
    assert_eq!(tdsm.per_phase.len(), 32);
    assert_eq!(tdsm.samples, test_set.windows.len() as u64);
    for terrain in Terrain::ALL {
        assert!(tdsm.confusion.row_total(terrain) > 0);
    }
    assert!(tdsm.accuracy > 0.9, "{tdsm:?}");
}
