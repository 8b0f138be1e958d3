//! A log recorded like a live session on a real robot (no simulator ground truth) trains and evaluates a
//! terrain model from the operator's terrain labels alone, through the `station` binary; without labels
//! it is refused with the file named.
#![allow(clippy::unwrap_used)] // Test helpers fail the test loudly, like the tests themselves.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use control::station::{OperatorEvent, Station, StepOutput, Tick};
use control::tdsm::Terrain;
use control::tdsm::synthetic::{SyntheticSettings, SyntheticWalker};
use protocol::GaitTag;
use session::record::RecordedCycle;
use station::runtime::record::LiveRecorder;
use station::setup::{WalkChoice, station_config};

const PERIODS: u32 = 8;

/// Walk `slope` (rad) for a whole log, the operator labelling it `terrain` half a period in (or never).
/// One terrain per log, as `station collect` records them: the paper's split takes the first periods of
/// each log for training.
fn record(path: &Path, seed: u64, slope: f64, terrain: Option<Terrain>) {
    let config = station_config(&WalkChoice::Gait).unwrap();
    let mut recorder = LiveRecorder::start(Some(path), "real-robot-test", &config).unwrap();
    let mut station = Station::new(config);
    let mut walker = SyntheticWalker::new(SyntheticSettings::default(), seed);
    let settings = *walker.settings();
    let frames_per_period = settings.period_ns / settings.frame_interval_ns;
    let mut output = StepOutput::default();
    let mut time = Duration::ZERO;
    for index in 0..u64::from(PERIODS) * frames_per_period {
        let frame = walker.next_frame(slope, GaitTag::Flat);
        let label = terrain.map(|terrain| [OperatorEvent::LabelTerrain(Some(terrain))]);
        let events: &[OperatorEvent] = match &label {
            Some(label) if index == frames_per_period / 2 => label,
            _ => &[],
        };
        let tick = Tick {
            time,
            sensors: Some(&frame),
            demonstration: None,
            events,
        };
        output.clear();
        station.step(&tick, &mut output);
        recorder.record_cycle(&RecordedCycle {
            time,
            frame: Some(&frame),
            events,
            demonstration: None,
            output: &output,
            truth: None,
            outcomes: &[],
            agent_events: &[],
        });
        time += Duration::from_nanos(settings.frame_interval_ns);
    }
    recorder.finish().unwrap();
}

fn station_command(arguments: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_station"))
        .args(arguments)
        .output()
        .unwrap()
}

#[test]
fn operator_labels_train_and_evaluate_a_model_and_unlabelled_logs_are_refused_by_name() {
    let directory = std::env::temp_dir().join(format!("station-labels-{}", std::process::id()));
    let labelled = directory.join("labelled");
    let unlabelled = directory.join("unlabelled");
    std::fs::create_dir_all(&labelled).unwrap();
    std::fs::create_dir_all(&unlabelled).unwrap();
    let slope = 4.0_f64.to_radians();
    for (seed, slope, terrain) in [
        (1, 0.0, Terrain::Flat),
        (2, slope, Terrain::Uphill),
        (3, -slope, Terrain::Downhill),
    ] {
        record(
            &labelled.join(format!("walk-{seed}.mcap")),
            seed,
            slope,
            Some(terrain),
        );
    }
    record(&unlabelled.join("walk-4.mcap"), 4, slope, None);
    let model = directory.join("model.json");
    let model_text = model.to_str().unwrap();

    let train = station_command(&[
        "tdsm",
        "train",
        "--logs",
        labelled.to_str().unwrap(),
        "--hidden",
        "4",
        "--iterations",
        "10",
        "--out",
        model_text,
    ]);
    assert!(
        train.status.success(),
        "{}",
        String::from_utf8_lossy(&train.stderr)
    );
    let eval = station_command(&[
        "tdsm",
        "eval",
        "--model",
        model_text,
        "--logs",
        labelled.to_str().unwrap(),
        "--png",
        directory.join("per_phase.png").to_str().unwrap(),
        "--json",
    ]);
    assert!(eval.status.success(), "{}", String::from_utf8_lossy(&eval.stderr));
    let report: serde_json::Value = serde_json::from_slice(&eval.stdout).unwrap();
    // Every class was labelled, so every class has test windows, and the labels are the walked terrain:
    // the synthetic slope signature is plain enough for a clearly better than chance score.
    let confusion = report["confusion"].as_object().unwrap();
    assert_eq!(confusion.len(), 3, "{report}");
    for (actual, row) in confusion {
        let total: u64 = row
            .as_object()
            .unwrap()
            .values()
            .map(|count| count.as_u64().unwrap())
            .sum();
        assert!(total > 0, "{actual} has no test windows: {report}");
    }
    assert!(report["accuracy"].as_f64().unwrap() > 0.8, "{report}");

    let refused = station_command(&[
        "tdsm",
        "train",
        "--logs",
        unlabelled.to_str().unwrap(),
        "--out",
        directory.join("refused.json").to_str().unwrap(),
    ]);
    assert!(!refused.status.success());
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(
        message.contains("walk-4.mcap") && message.contains("nothing labels the frames"),
        "{message}"
    );
    std::fs::remove_dir_all(directory).unwrap();
}
