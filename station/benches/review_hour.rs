//! The review player on a one-hour lockstep log (targets: open ≤ 1 s, seek ≤ 100 ms). The file-level
//! figures, side by side with Python's `mcap` reader, are `logs`' `review_hour` bench.
//!
//! The log is made once and cached under `target/bench-cache/`: a 60 s lockstep walk recorded by the
//! station, tiled 60 times in log time (every message of the walk shifted by 60 s per copy, chunks closed
//! every 0.5 s of log time as the live recorder does). Measured: `logs info`, opening the index, the
//! review player's open (summaries and the first sensor window; the timeline is built by a thread of its
//! own) and seek, and once, the whole timeline pass.
//!
//! `cargo bench -p station --bench review_hour`

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use station::lockstep::walk::{NoCorrection, WalkPlan, run_walk};
use station::lockstep::{LockstepConfig, LockstepRecorder};
use station::runtime::review::ReviewPlayer;
use station::setup::{WalkChoice, station_config};

const COPIES: u64 = 60;
const WALK: Duration = Duration::from_secs(60);

fn cache() -> PathBuf {
    let directory = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/bench-cache");
    std::fs::create_dir_all(&directory).unwrap();
    directory
}

fn record_walk(path: &Path) {
    let station = station_config(&WalkChoice::Gait).unwrap();
    let config = LockstepConfig {
        sim: sim::SimConfig::default(),
        executor: Default::default(),
        station,
    };
    let session = logs::SessionInfo::new("lockstep", "sim");
    let recorder = LockstepRecorder::create(path, &session, &config.station).unwrap();
    run_walk(
        config,
        &WalkPlan::for_duration(WALK),
        Some(recorder),
        &mut NoCorrection,
    )
    .unwrap();
}

/// Tile the walk `COPIES` times in log time into `out`, with the walk's schemas, channels, metadata and
/// attachments, zstd chunks closed every 0.5 s of log time.
fn tile(walk: &Path, out: &Path) {
    let bytes = std::fs::read(walk).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let stats = summary.stats.as_ref().unwrap();
    let span = stats.message_end_time - stats.message_start_time + 12_000_000;
    let partial = out.with_extension("partial");
    let sink = std::io::BufWriter::new(std::fs::File::create(&partial).unwrap());
    let options = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_level(1)
        .chunk_size(Some(4 * 1024 * 1024));
    let mut writer = mcap::Writer::with_options(sink, options).unwrap();
    for index in &summary.metadata_indexes {
        writer
            .write_metadata(&mcap::read::metadata(&bytes, index).unwrap())
            .unwrap();
    }
    for index in &summary.attachment_indexes {
        writer
            .attach(&mcap::read::attachment(&bytes, index).unwrap())
            .unwrap();
    }
    let mut ids = BTreeMap::new();
    for (id, channel) in &summary.channels {
        let schema = channel.schema.as_ref().unwrap();
        let schema_id = writer
            .add_schema(&schema.name, &schema.encoding, &schema.data)
            .unwrap();
        let channel_id = writer
            .add_channel(
                schema_id,
                &channel.topic,
                &channel.message_encoding,
                &channel.metadata,
            )
            .unwrap();
        ids.insert(*id, channel_id);
    }
    let mut messages: Vec<mcap::Message> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .collect();
    messages.sort_by_key(|message| message.log_time);
    let mut next_flush = stats.message_start_time + 500_000_000;
    for copy in 0..COPIES {
        let shift = copy * span;
        for message in &messages {
            let log_time = message.log_time + shift;
            if log_time >= next_flush {
                writer.flush().unwrap();
                next_flush = log_time + 500_000_000;
            }
            let header = mcap::records::MessageHeader {
                channel_id: ids[&message.channel.id],
                sequence: message.sequence,
                log_time,
                publish_time: message.publish_time + shift,
            };
            writer.write_to_known_channel(&header, &message.data).unwrap();
        }
    }
    writer.finish().unwrap();
    drop(writer);
    std::fs::rename(&partial, out).unwrap();
}

fn hour_log() -> PathBuf {
    let directory = cache();
    let walk = directory.join("review_walk_60s.mcap");
    let hour = directory.join("review_hour.mcap");
    if !hour.exists() {
        let started = Instant::now();
        if !walk.exists() {
            record_walk(&walk);
        }
        tile(&walk, &hour);
        eprintln!(
            "made {} in {:.1} s",
            hour.display(),
            started.elapsed().as_secs_f64()
        );
    }
    hour
}

fn review_hour(criterion: &mut Criterion) {
    let path = hour_log();
    let bytes = std::fs::metadata(&path).unwrap().len();
    let index = logs::LogIndex::open(&path).unwrap();
    let span = Duration::from_nanos(index.end_unix_ns() - index.start_unix_ns());
    eprintln!(
        "log: {} messages, {:.1} MB, {:.0} s",
        index.message_count(),
        bytes as f64 / 1e6,
        span.as_secs_f64()
    );
    drop(index);

    let started = Instant::now();
    let mut player = ReviewPlayer::open(&path).unwrap();
    let opened = started.elapsed();
    player.wait_for_timeline(Duration::from_secs(600)).unwrap();
    eprintln!(
        "review: open {:.0} ms, whole timeline ready after {:.2} s ({} marks)",
        opened.as_secs_f64() * 1e3,
        started.elapsed().as_secs_f64(),
        player.timeline().len()
    );

    let mut group = criterion.benchmark_group("review_hour");
    group.sample_size(10);
    group.bench_function("logs_info", |bencher| bencher.iter(|| logs::info(&path).unwrap()));
    group.bench_function("index_open", |bencher| {
        bencher.iter(|| logs::LogIndex::open(&path).unwrap())
    });
    let mut far = false;
    group.bench_function("review_open", |bencher| {
        bencher.iter(|| ReviewPlayer::open(&path).unwrap())
    });
    group.bench_function("review_seek", |bencher| {
        bencher.iter(|| {
            far = !far;
            let target = if far { span.mul_f64(0.8) } else { span.mul_f64(0.3) };
            player.seek_to(target).unwrap();
        });
    });
    group.finish();
}

criterion_group!(benches, review_hour);
criterion_main!(benches);
