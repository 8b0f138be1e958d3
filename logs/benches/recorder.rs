//! Recorder speed: sustained messages per second with zstd (target ≥ 200k/s), side by side with Python's
//! `mcap` writer on the same messages, and the size of a one-hour live session estimated from a minute of
//! realistic traffic (target ≤ 150 MB).
//!
//! `cargo bench -p logs --bench recorder`

mod fixtures;

use std::hint::black_box;
use std::io::Write;
use std::path::Path;
use std::process::Command;
use std::time::{Duration, Instant};

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use logs::{MessageTime, Recorder, RecorderOptions, SessionInfo, Topic, VirtualClock};

use fixtures::session_model::{Traffic, record_session};
use fixtures::{BenchMessage, TempDir, bench_messages};

const MESSAGES: usize = 100_000;

/// Record every message (waiting for queue space, so none is dropped). Returns the time until the
/// recorder thread has written the last one (the sustained rate) and the time including `finish`, whose
/// summary write and fsync depend mostly on the disk and on what else is writing to it.
fn record_all(path: &Path, messages: &[BenchMessage]) -> (Duration, Duration) {
    let clock = VirtualClock::new();
    let start = Instant::now();
    let recorder = Recorder::create(
        path,
        &SessionInfo::new("bench", "none"),
        RecorderOptions::default(),
        clock.clone(),
    )
    .expect("create");
    let topic = Topic::<BenchMessage>::new("/bench");
    for message in messages {
        clock.advance(Duration::from_micros(1));
        let now = recorder.now_unix_ns();
        recorder.record_waiting(&topic, message, MessageTime::sample(now, now, message.sequence));
    }
    while recorder.stats().written < messages.len() as u64 {
        std::thread::sleep(Duration::from_micros(200));
    }
    let sustained = start.elapsed();
    let report = recorder.finish().expect("finish");
    assert_eq!(report.messages_written, messages.len() as u64);
    (sustained, start.elapsed())
}

fn throughput(criterion: &mut Criterion) {
    let directory = TempDir::new("recorder");
    let messages = bench_messages(MESSAGES);
    let mut group = criterion.benchmark_group("recorder");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(10));
    group.throughput(Throughput::Elements(MESSAGES as u64));
    let mut run = 0_u32;
    group.bench_function("record_100k_zstd", |bencher| {
        bencher.iter_custom(|iterations| {
            let mut total = Duration::ZERO;
            for _ in 0..iterations {
                run += 1;
                let path = directory.0.join(format!("run{run}.mcap"));
                total += record_all(&path, &messages).0;
                let _ = std::fs::remove_file(&path);
            }
            total
        });
    });
    group.finish();

    // The caller's side alone: serialize into a pooled buffer and try_send, with the queue drained.
    let path = directory.0.join("caller.mcap");
    let recorder = Recorder::create(
        &path,
        &SessionInfo::new("bench", "none"),
        RecorderOptions::default(),
        VirtualClock::new(),
    )
    .expect("create");
    let topic = Topic::<BenchMessage>::new("/bench");
    let message = messages[1].clone();
    criterion.bench_function("recorder/try_record_call", |bencher| {
        bencher.iter(|| black_box(recorder.try_record(&topic, black_box(&message))));
    });
    let stats = recorder.stats();
    eprintln!(
        "try_record_call: {} queued, {} dropped (queue full while the thread caught up)",
        stats.queued, stats.dropped_queue_full
    );
    drop(recorder);

    compare_with_python(&directory, &messages);
}

/// User plus system CPU time of this process so far, from /proc (Linux; NaN elsewhere). Ticks are 1/100 s.
fn process_cpu_seconds() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let after_name = stat.rsplit_once(')').map(|(_, rest)| rest).unwrap_or("");
    let fields: Vec<&str> = after_name.split_whitespace().collect();
    let ticks = |index: usize| fields.get(index).and_then(|field| field.parse::<f64>().ok());
    match (ticks(11), ticks(12)) {
        (Some(user), Some(system)) => (user + system) / 100.0,
        _ => f64::NAN,
    }
}

/// Same messages through Python's writer; prints both rates and the ratio.
fn compare_with_python(directory: &TempDir, messages: &[BenchMessage]) {
    let input = directory.0.join("messages.jsonl");
    let mut file = std::io::BufWriter::new(std::fs::File::create(&input).expect("create input"));
    let header = serde_json::json!({
        "topic": "/bench",
        "schema_name": "BenchMessage",
        "schema": schemars::schema_for!(BenchMessage),
    });
    writeln!(file, "{header}").expect("write");
    for message in messages {
        writeln!(file, "{}", serde_json::to_string(message).expect("json")).expect("write");
    }
    drop(file);
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("benches/python_writer.py");
    let python_output = directory.0.join("python.mcap");
    let ours_path = directory.0.join("ours.mcap");
    let cpu_before = process_cpu_seconds();
    let (sustained, with_finish) = record_all(&ours_path, messages);
    let cpu = process_cpu_seconds() - cpu_before;
    eprintln!(
        "ours: {:.0} messages per CPU-second of the whole process (both threads; independent of how busy the machine is)",
        messages.len() as f64 / cpu
    );
    let ours_rate = messages.len() as f64 / with_finish.as_secs_f64();
    eprintln!(
        "ours: {:.0} msg/s until the last message was written, {:.0} msg/s including finish and fsync",
        messages.len() as f64 / sustained.as_secs_f64(),
        ours_rate
    );
    let ours_bytes = std::fs::metadata(&ours_path).map(|m| m.len()).unwrap_or(0);
    match Command::new("python3")
        .arg(&script)
        .arg(&input)
        .arg(&python_output)
        .output()
    {
        Ok(output) if output.status.success() => {
            let text = String::from_utf8_lossy(&output.stdout);
            let result: serde_json::Value = serde_json::from_str(text.trim()).unwrap_or_default();
            let python_rate = result["messages_per_second"].as_f64().unwrap_or(f64::NAN);
            eprintln!(
                "side by side, {} messages of ~{} B JSON, zstd, both including finish: ours {:.0} msg/s ({} B), python mcap {:.0} msg/s ({} B): ratio {:.1}x",
                messages.len(),
                serde_json::to_vec(&messages[0]).map(|v| v.len()).unwrap_or(0),
                ours_rate,
                ours_bytes,
                python_rate,
                result["bytes"],
                ours_rate / python_rate
            );
        }
        Ok(output) => eprintln!(
            "python mcap writer failed: {}",
            String::from_utf8_lossy(&output.stderr)
        ),
        Err(error) => eprintln!("python3 not available ({error}); ours alone: {ours_rate:.0} msg/s"),
    }
}

fn session_size(criterion: &mut Criterion) {
    let directory = TempDir::new("session");
    let minute = directory.0.join("minute.mcap");
    for traffic in [Traffic::Walking, Traffic::WhiteNoise] {
        let bytes = record_session(&minute, 60, traffic, RecorderOptions::default());
        let _ = std::fs::remove_file(&minute);
        eprintln!(
            "one minute of live traffic ({traffic:?} joints): {bytes} bytes; one hour estimated at {:.1} MB (target <= 150 MB)",
            bytes as f64 * 60.0 / 1e6
        );
    }
    let mut group = criterion.benchmark_group("session");
    group.sample_size(10);
    let mut run = 0_u32;
    group.bench_function("record_one_minute_live_traffic", |bencher| {
        bencher.iter(|| {
            run += 1;
            let path = directory.0.join(format!("m{run}.mcap"));
            black_box(record_session(
                &path,
                60,
                Traffic::Walking,
                RecorderOptions::default(),
            ));
            let _ = std::fs::remove_file(&path);
        });
    });
    group.finish();
}

criterion_group!(benches, throughput, session_size);
criterion_main!(benches);
