//! `logs info`, opening and seeking on a one-hour live log (targets: open ≤ 1 s, seek ≤ 100 ms), with
//! Python's `mcap` reader on the same file side by side.
//!
//! The log is made once and cached under `target/bench-cache/`: an hour of the synthetic live session
//! (`fixtures::session_model`: 83 Hz walking sensor frames, corrections, pad samples, terrain estimates,
//! link statistics, events), one file (rotation off), chunks of 112 KiB of JSON, about what the live
//! recorder closes every 0.5 s. Opening reads only the summary; a seek reads only the chunks of its window,
//! found through the chunk indexes; `info` reads the message indexes and decompresses only the chunks that
//! hold events.
//!
//! `cargo bench -p logs --bench review_hour`

mod fixtures;

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use logs::{LogIndex, RecorderOptions, Rotation};

use fixtures::session_model::{Traffic, record_session};

const WINDOW_NS: u64 = 3_500_000_000;

fn hour_log() -> PathBuf {
    let directory = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/bench-cache");
    let _ = std::fs::create_dir_all(&directory);
    let path = directory.join("logs_live_hour.mcap");
    if !path.exists() {
        let partial = directory.join("logs_live_hour.partial.mcap");
        let _ = std::fs::remove_file(&partial);
        let started = Instant::now();
        let options = RecorderOptions {
            chunk_size: 112 * 1024,
            rotation: Rotation::NEVER,
            ..RecorderOptions::default()
        };
        record_session(&partial, 3_600, Traffic::Walking, options);
        std::fs::rename(&partial, &path).expect("cache the hour log");
        eprintln!(
            "made {} in {:.0} s",
            path.display(),
            started.elapsed().as_secs_f64()
        );
    }
    path
}

fn median(mut samples: Vec<f64>) -> f64 {
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// Our open and seek timed exactly as `python_review.py` times Python's: medians of 5 rounds.
fn ours(path: &Path) -> (f64, f64, usize) {
    let mut opens = Vec::new();
    let mut seeks = Vec::new();
    let mut frames = 0;
    for round in 0..5_u64 {
        let started = Instant::now();
        let mut index = LogIndex::open(path).expect("open");
        opens.push(started.elapsed().as_secs_f64() * 1e3);
        let start = index.start_unix_ns();
        let position = start + (index.end_unix_ns() - start) * (3 + round % 5) / 8;
        let started = Instant::now();
        frames = index
            .topic_between("/robot/sensors", position - WINDOW_NS, position + 1)
            .expect("seek")
            .len();
        seeks.push(started.elapsed().as_secs_f64() * 1e3);
    }
    (median(opens), median(seeks), frames)
}

fn python(path: &Path) -> Option<serde_json::Value> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/python_review.py");
    let output = std::process::Command::new("python3")
        .arg(script)
        .arg(path)
        .arg("5")
        .output()
        .ok()?;
    if !output.status.success() {
        eprintln!("python mcap reader: {}", String::from_utf8_lossy(&output.stderr));
        return None;
    }
    serde_json::from_slice(&output.stdout).ok()
}

fn review_hour(criterion: &mut Criterion) {
    let path = hour_log();
    let index = LogIndex::open(&path).expect("open");
    let bytes = std::fs::metadata(&path).map(|meta| meta.len()).unwrap_or(0);
    eprintln!(
        "log: {} messages, {:.1} MB, {:.0} s",
        index.message_count(),
        bytes as f64 / 1e6,
        (index.end_unix_ns() - index.start_unix_ns()) as f64 / 1e9
    );
    drop(index);
    let (open_ms, seek_ms, frames) = ours(&path);
    match python(&path) {
        Some(python) => {
            let python_open = python["open_ms"].as_f64().unwrap_or(f64::NAN);
            let python_seek = python["seek_ms"].as_f64().unwrap_or(f64::NAN);
            eprintln!(
                "side by side, medians of 5: open (summary) ours {open_ms:.1} ms, Python mcap {python_open:.1} ms \
                 ({:.1}x); seek (3.5 s of sensor frames, {frames} frames; Python {} frames) ours {seek_ms:.1} ms, \
                 Python mcap {python_seek:.1} ms ({:.1}x)",
                python_open / open_ms,
                python["frames_per_seek"],
                python_seek / seek_ms
            );
        }
        None => eprintln!(
            "Python's mcap reader is not installed: ours open {open_ms:.1} ms, seek {seek_ms:.1} ms"
        ),
    }
    let mut group = criterion.benchmark_group("review_hour");
    group.sample_size(10);
    group.bench_function("logs_info", |bencher| {
        bencher.iter(|| black_box(logs::info(&path).expect("info")));
    });
    group.bench_function("open", |bencher| {
        bencher.iter(|| black_box(LogIndex::open(&path).expect("open")));
    });
    let mut index = LogIndex::open(&path).expect("open");
    let start = index.start_unix_ns();
    let span = index.end_unix_ns() - start;
    let mut step = 0_u64;
    group.bench_function("seek_3_5_s_window", |bencher| {
        bencher.iter(|| {
            step = (step + 1) % 7;
            let position = start + span * (step + 1) / 8;
            black_box(
                index
                    .topic_between("/robot/sensors", position - WINDOW_NS, position + 1)
                    .expect("seek"),
            )
        });
    });
    group.bench_function("open_and_seek", |bencher| {
        bencher.iter(|| {
            step = (step + 1) % 7;
            let position = start + span * (step + 1) / 8;
            let mut opened = LogIndex::open(&path).expect("open");
            black_box(opened.latest_at("/robot/sensors", position).expect("seek"))
        });
    });
    group.finish();
}

criterion_group!(benches, review_hour);
criterion_main!(benches);
