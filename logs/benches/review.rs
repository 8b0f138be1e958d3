//! Review speed on a 1M-message file made here in a temp dir: `logs info` (target ≤ 1 s), opening the index
//! and seeking (target ≤ 100 ms), reading a one-second window.
//!
//! `cargo bench -p logs --bench review`

mod fixtures;

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use logs::{LogIndex, MessageTime, Recorder, RecorderOptions, SessionInfo, Topic, VirtualClock};

use fixtures::{TempDir, bench_messages};

const MESSAGES: usize = 1_000_000;

/// 1M messages over four topics at 1 kHz total (about 17 minutes), with an event every 10 s.
fn write_fixture(path: &Path) {
    let clock = VirtualClock::new();
    let recorder = Recorder::create(
        path,
        &SessionInfo::new("bench", "none"),
        RecorderOptions::default(),
        clock.clone(),
    )
    .expect("create");
    let topics = [
        Topic::<fixtures::BenchMessage>::new("/robot/sensors"),
        Topic::<fixtures::BenchMessage>::new("/operator/pad"),
        Topic::<fixtures::BenchMessage>::new("/station/terrain"),
        Topic::<fixtures::BenchMessage>::new("/station/corrections"),
    ];
    let messages = bench_messages(10_000);
    for index in 0..MESSAGES {
        clock.advance(Duration::from_millis(1));
        let now = recorder.now_unix_ns();
        let time = MessageTime::sample(now, now, index as u64);
        recorder.record_waiting(&topics[index % 4], &messages[index % messages.len()], time);
        if index % 10_000 == 0 {
            recorder.try_log(logs::LogLevel::Info, "bench", "marker");
        }
    }
    recorder.finish().expect("finish");
}

fn review(criterion: &mut Criterion) {
    let directory = TempDir::new("review");
    let path = directory.0.join("million.mcap");
    let started = Instant::now();
    write_fixture(&path);
    let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
    eprintln!(
        "fixture: {MESSAGES} messages, {bytes} bytes, written in {:.2} s",
        started.elapsed().as_secs_f64()
    );
    let mut group = criterion.benchmark_group("review_1m");
    group.sample_size(10);
    group.bench_function("logs_info", |bencher| {
        bencher.iter(|| black_box(logs::info(&path).expect("info")));
    });
    let mut index = LogIndex::open(&path).expect("open");
    let start = index.start_unix_ns();
    let span = index.end_unix_ns() - start;
    let mut position = 0_u64;
    group.bench_function("open_and_seek", |bencher| {
        bencher.iter(|| {
            let mut opened = LogIndex::open(&path).expect("open");
            position = (position + span / 7) % span;
            black_box(
                opened
                    .latest_at("/robot/sensors", start + position)
                    .expect("seek"),
            )
        });
    });
    group.bench_function("seek_latest_value", |bencher| {
        bencher.iter(|| {
            position = (position + span / 7) % span;
            black_box(index.latest_at("/robot/sensors", start + position).expect("seek"))
        });
    });
    group.bench_function("read_one_second_window", |bencher| {
        bencher.iter(|| {
            position = (position + span / 7) % (span - 1_000_000_000);
            let window = start + position;
            black_box(
                index
                    .messages_between(window, window + 1_000_000_000)
                    .expect("window"),
            )
        });
    });
    group.finish();
}

criterion_group!(benches, review);
criterion_main!(benches);
