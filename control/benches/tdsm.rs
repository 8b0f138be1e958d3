//! Criterion benchmarks of TDSM: one classification (target ≤ 1 µs; the paper's Python took 6.06 ms) with a
//! synthetic 21-input network and with the shipped model, the recognizer's cost per 83 Hz frame, and
//! training one phase with Levenberg–Marquardt.
//!
//! Two bench commands run outside criterion:
//! - `cargo bench -p control --bench tdsm -- --train-all` trains all 32 classifiers on a paper-sized
//!   synthetic set (10 sets × 10 periods × 3 terrains, first 5 periods train) on one thread and on every
//!   core, and prints the wall time (target ≤ 60 s);
//! - `cargo bench -p control --bench tdsm -- --export-numpy FILE` writes the model's weights, test windows
//!   and Rust's outputs as JSON for `control/benches/tdsm_numpy.py FILE`, which checks that NumPy computes
//!   the same probabilities and times the same network.

use std::hint::black_box;
use std::time::{Duration, Instant};

use control::tdsm::synthetic::{SyntheticSettings, SyntheticWalker};
use control::tdsm::{
    Dataset, FeatureSpec, LabelledWindow, Split, TdsmModel, Terrain, TrainingConfig, train, train_phase,
};
use control::terrain::{DeciderConfig, TerrainRecognizer};
use criterion::{Criterion, criterion_group};
use protocol::GaitTag;

/// The paper's data volume from the synthetic walker: 10 sets × `periods` periods per terrain.
fn paper_sized(periods: u32) -> Dataset {
    let Ok(mut dataset) = Dataset::new(FeatureSpec::default()) else {
        exit("the default feature spec is invalid");
    };
    let mut set = 0;
    for terrain in Terrain::ALL {
        let slope = match terrain {
            Terrain::Uphill => 4.0_f64.to_radians(),
            Terrain::Flat => 0.0,
            Terrain::Downhill => -4.0_f64.to_radians(),
        };
        for _ in 0..10 {
            let frames = SyntheticWalker::new(SyntheticSettings::default(), 1000 + u64::from(set)).record(
                periods,
                slope,
                GaitTag::Flat,
            );
            if dataset
                .add_recording(set, frames.iter().map(|frame| (frame, terrain)))
                .is_err()
            {
                exit("adding a synthetic recording failed");
            }
            set += 1;
        }
    }
    dataset
}

fn exit(message: &str) -> ! {
    eprintln!("tdsm bench: {message}");
    std::process::exit(1)
}

fn trained_model(dataset: &Dataset, config: &TrainingConfig) -> TdsmModel {
    match train(dataset, config) {
        Ok((model, _)) => model,
        Err(error) => exit(&error.to_string()),
    }
}

fn classification(criterion: &mut Criterion) {
    let (train_set, test_set) = paper_sized(2).split(Split::FirstPeriods { train_periods: 1 });
    let config = TrainingConfig {
        max_iterations: 5,
        ..TrainingConfig::default()
    };
    let model = trained_model(&train_set, &config);
    let windows: Vec<&LabelledWindow> = test_set.windows.iter().take(320).collect();
    let mut next = 0;
    criterion.bench_function("tdsm classify one phase (21 inputs, 10 hidden)", |bencher| {
        bencher.iter(|| {
            next = (next + 1) % windows.len();
            let window = windows[next];
            black_box(
                model
                    .classify(black_box(window.slot), black_box(&window.features))
                    .ok(),
            )
        })
    });

    // The shipped models (paper timing: 9 signals × 4 delays = 36 inputs; ordinary timing likewise), read
    // straight from their files' JSON because `calibration` depends on `control`, not the other way round.
    for (timing, file) in [
        ("paper", "tdsm_model.json"),
        ("ordinary", "tdsm_model_ordinary.json"),
    ] {
        let Some(shipped) = shipped_model(file) else {
            continue;
        };
        let inputs = shipped.spec.input_count();
        let slots = shipped.spec.slot_count.max(1);
        let mut random = control::tdsm::SeededRandom::new(3);
        let windows: Vec<Vec<f64>> = (0..64)
            .map(|_| (0..inputs).map(|_| random.normal()).collect())
            .collect();
        let mut next = 0;
        let name = format!("tdsm classify one slot, shipped {timing} model ({inputs} inputs)");
        criterion.bench_function(&name, |bencher| {
            bencher.iter(|| {
                next = (next + 1) % windows.len();
                let slot = (next % usize::from(slots)) as u16;
                black_box(shipped.classify(black_box(slot), black_box(&windows[next])).ok())
            })
        });
    }

    let Ok(mut recognizer) = TerrainRecognizer::new(model, DeciderConfig::default()) else {
        exit("the trained model was refused");
    };
    let frames = SyntheticWalker::new(SyntheticSettings::default(), 5).record(4, 0.0, GaitTag::Flat);
    let mut index = 0;
    criterion.bench_function("tdsm recognizer, one 83 Hz frame", |bencher| {
        bencher.iter(|| {
            // On wrapping around the robot clock goes back, which the delay line treats as a restart.
            index = (index + 1) % frames.len();
            black_box(recognizer.observe(black_box(&frames[index])).is_some())
        })
    });
}

/// The model of `calibration/data/FILE`, if the file is there and parses.
fn shipped_model(file: &str) -> Option<TdsmModel> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../calibration/data")
        .join(file);
    let text = std::fs::read_to_string(&path).ok()?;
    let document: serde_json::Value = serde_json::from_str(&text).ok()?;
    let model: TdsmModel = serde_json::from_value(document["content"]["model"].clone()).ok()?;
    model.validate().ok()?;
    Some(model)
}

fn training(criterion: &mut Criterion) {
    let (train_set, _) = paper_sized(10).split(Split::default());
    let windows: Vec<&LabelledWindow> = train_set.windows.iter().filter(|w| w.slot == 7).collect();
    let config = TrainingConfig::default();
    let mut group = criterion.benchmark_group("tdsm training");
    group.sample_size(10).measurement_time(Duration::from_secs(8));
    group.bench_function("one phase, LM, 150 windows", |bencher| {
        bencher.iter(|| black_box(train_phase(7, 21, black_box(&windows), &config).is_ok()))
    });
    group.finish();
}

criterion_group!(benches, classification, training);

/// `--train-all`: all 32 classifiers, one thread and then every core.
fn train_all() {
    let dataset = paper_sized(10);
    let (train_set, test_set) = dataset.split(Split::default());
    let config = TrainingConfig::default();
    let started = Instant::now();
    let (model, report) = match train(&train_set, &config) {
        Ok(result) => result,
        Err(error) => exit(&error.to_string()),
    };
    let single = started.elapsed();
    let threads = std::thread::available_parallelism().map_or(1, usize::from);
    let per_phase: Vec<Vec<&LabelledWindow>> = (0..32)
        .map(|phase| train_set.windows.iter().filter(|w| w.slot == phase).collect())
        .collect();
    let started = Instant::now();
    std::thread::scope(|scope| {
        for thread in 0..threads {
            let per_phase = &per_phase;
            scope.spawn(move || {
                for phase in (0..32u16).filter(|phase| usize::from(*phase) % threads == thread) {
                    black_box(train_phase(phase, 21, &per_phase[usize::from(phase)], &config).is_ok());
                }
            });
        }
    });
    let parallel = started.elapsed();
    let accuracy = control::tdsm::evaluate(&model, &test_set).map_or(f64::NAN, |result| result.accuracy);
    println!(
        "trained 32 classifiers on {} windows ({} per phase), LM, hidden {}, ≤{} iterations: \
         {:.2} s on 1 thread, {:.2} s on {threads} threads; worst training MSE {:.2e}; \
         held-out accuracy {:.2} % (synthetic data)",
        train_set.windows.len(),
        train_set.windows.len() / 32,
        config.hidden_count,
        config.max_iterations,
        single.as_secs_f64(),
        parallel.as_secs_f64(),
        report.worst_mse(),
        100.0 * accuracy
    );
}

/// `--export-numpy FILE`: weights, windows and Rust's outputs for the NumPy comparison script.
fn export_numpy(path: &str) {
    let (train_set, test_set) = paper_sized(2).split(Split::FirstPeriods { train_periods: 1 });
    let config = TrainingConfig {
        max_iterations: 5,
        ..TrainingConfig::default()
    };
    let model = trained_model(&train_set, &config);
    let windows: Vec<&LabelledWindow> = test_set.windows.iter().take(2000).collect();
    let expected: Vec<[f64; 3]> = windows
        .iter()
        .map(|window| {
            model
                .classify(window.slot, &window.features)
                .map_or([f64::NAN; 3], |result| {
                    let p = result.probabilities;
                    [p.uphill, p.flat, p.downhill]
                })
        })
        .collect();
    let started = Instant::now();
    let repeats = 200;
    for _ in 0..repeats {
        for window in &windows {
            black_box(model.classify(window.slot, black_box(&window.features)).ok());
        }
    }
    let rust_seconds = started.elapsed().as_secs_f64() / (repeats * windows.len()) as f64;
    let phases: Vec<serde_json::Value> = model
        .phases
        .iter()
        .map(|phase| {
            serde_json::json!({
                "mean": phase.normalisation.mean, "scale": phase.normalisation.scale,
                "hidden_weights": phase.network.hidden.weights, "hidden_biases": phase.network.hidden.biases,
                "output_weights": phase.network.output.weights, "output_biases": phase.network.output.biases,
                "inputs": phase.network.input_count(), "hidden": phase.network.hidden_count(),
            })
        })
        .collect();
    let document = serde_json::json!({
        "phases": phases,
        "windows": windows.iter().map(|w| &w.features).collect::<Vec<_>>(),
        "window_phases": windows.iter().map(|w| w.slot).collect::<Vec<_>>(),
        "expected": expected,
        "rust_seconds_per_classification": rust_seconds,
    });
    match std::fs::write(path, document.to_string()) {
        Ok(()) => println!(
            "wrote {path}: {} windows; Rust: {:.1} ns per classification",
            windows.len(),
            rust_seconds * 1e9
        ),
        Err(error) => exit(&format!("{path}: {error}")),
    }
}

fn main() {
    let arguments: Vec<String> = std::env::args().collect();
    if arguments.iter().any(|argument| argument == "--train-all") {
        train_all();
        return;
    }
    if let Some(position) = arguments.iter().position(|argument| argument == "--export-numpy") {
        let path = arguments
            .get(position + 1)
            .map_or("target/tdsm_numpy.json", String::as_str);
        export_numpy(path);
        return;
    }
    benches();
    Criterion::default().configure_from_args().final_summary();
}
