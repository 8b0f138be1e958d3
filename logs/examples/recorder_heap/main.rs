//! Live heap held by the MCAP recorder as a recording grows, chunk by chunk: the measurement behind the
//! operator UI's RSS growth while it records (docs/reliability.md).
//!
//! A counting global allocator (`stats_alloc`, all threads) gives live bytes = allocated − freed. The run
//! records what a live loopback session writes (`/robot/sensors`, `/sim/ground_truth`, `/station/inputs`,
//! `/station/outputs` every 12 ms step, `/link/statistics` and `/pad/samples` once a second, an `/events`
//! line a minute) on simulated time as fast as it can, closing a chunk every 0.5 s of simulated time (the
//! live flush interval) with `mark_key_event`, so the chunk count is exact. The payloads are stand-ins of
//! about the live sizes except the real `SensorFrame`: what the writer keeps per chunk does not depend on
//! them. Beside each sample it prints a model: a `Vec<mcap::records::ChunkIndex>` built the way the writer
//! builds its own (one pushed per chunk, with one message-index offset per channel in that chunk), measured
//! with the same allocator.
//!
//!     cargo run -p logs --example recorder_heap -- --chunks 2000 --every 200
//!     cargo run -p logs --example recorder_heap -- --writer         # bare mcap::Writer
//!     cargo run -p logs --example recorder_heap -- --inspect FILE   # model a finished file
//!
//! Options: `--dir D` (default /dev/shm, where the per-chunk fsync is free, else the temp dir); `--burst`
//! waits for the recorder thread once a chunk instead of once a step, so the producer runs up to a chunk
//! ahead as in a batch run; `--exit-unfinished` exits right after the last sample, so that a heap profiler
//! (`heaptrack`) reports everything still held, with where it was allocated; `--no-model` skips the model,
//! whose own allocations would otherwise stay in the process's RSS.

mod measure;
mod session;

use std::alloc::System;
use std::collections::BTreeMap;
use std::error::Error;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use logs::recorder::{MessageTime, RecorderOptions};
use logs::{LogLevel, MonotonicClock, Recorder, SessionInfo, Topic};
use mcap::records::MessageHeader;
use mcap::{Compression, WriteOptions, Writer};
use protocol::SensorFrame;
use schemars::JsonSchema;
use stats_alloc::{INSTRUMENTED_SYSTEM, StatsAlloc};

use measure::{Table, inspect, live_bytes};
use session::{Health, Json, START_UNIX_NS, Session, StepInput, StepOutput, Truth};

#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// Samples taken before this many chunks are warm-up (buffer pool, zstd context, channels).
const WARM_UP_CHUNKS: usize = 20;

/// Whether to sample after `chunks` chunks.
fn sample_due(chunks: usize, every: usize) -> bool {
    chunks == WARM_UP_CHUNKS || chunks.is_multiple_of(every)
}

struct Settings {
    chunks: usize,
    every: usize,
    dir: PathBuf,
    writer: bool,
    burst: bool,
    model: bool,
    exit_unfinished: bool,
    inspect: Option<PathBuf>,
}

fn settings() -> Result<Settings, Box<dyn Error>> {
    let shm = Path::new("/dev/shm");
    let mut settings = Settings {
        chunks: 2_000,
        every: 200,
        dir: if shm.is_dir() {
            shm.to_path_buf()
        } else {
            std::env::temp_dir()
        },
        writer: false,
        burst: false,
        model: true,
        exit_unfinished: false,
        inspect: None,
    };
    let mut arguments = std::env::args().skip(1);
    while let Some(argument) = arguments.next() {
        let mut value = || {
            arguments
                .next()
                .ok_or_else(|| format!("{argument} needs a value"))
        };
        match argument.as_str() {
            "--chunks" => settings.chunks = value()?.parse()?,
            "--every" => settings.every = value()?.parse::<usize>()?.max(1),
            "--dir" => settings.dir = PathBuf::from(value()?),
            "--inspect" => settings.inspect = Some(PathBuf::from(value()?)),
            "--writer" => settings.writer = true,
            "--burst" => settings.burst = true,
            "--no-model" => settings.model = false,
            "--exit-unfinished" => settings.exit_unfinished = true,
            other => return Err(format!("unknown argument {other}").into()),
        }
    }
    Ok(settings)
}

fn main() -> Result<(), Box<dyn Error>> {
    let settings = settings()?;
    if let Some(path) = &settings.inspect {
        return inspect(path);
    }
    let path = settings
        .dir
        .join(format!("recorder_heap_{}.mcap", std::process::id()));
    let started = Instant::now();
    let result = if settings.writer {
        run_writer(&settings, &path)
    } else {
        run_recorder(&settings, &path)
    };
    let bytes = std::fs::metadata(&path)
        .map(|metadata| metadata.len())
        .unwrap_or(0);
    let _ = std::fs::remove_file(&path);
    result?;
    println!("file {bytes} bytes, {:.1} s", started.elapsed().as_secs_f64());
    Ok(())
}

/// Through `logs::Recorder`, as the station records.
fn run_recorder(settings: &Settings, path: &Path) -> Result<(), Box<dyn Error>> {
    let options = RecorderOptions {
        // Only the key events cut chunks, so that each is exactly 0.5 s of simulated time.
        flush_interval: Duration::from_secs(3_600),
        sync_interval: Duration::from_secs(3_600),
        ..RecorderOptions::default()
    };
    let recorder = Recorder::create(
        path,
        &SessionInfo::new("live", "heap"),
        options,
        MonotonicClock::new(),
    )?;
    let topics = (
        Topic::<SensorFrame>::new("/robot/sensors"),
        Topic::<Truth>::new("/sim/ground_truth"),
        Topic::<StepInput>::new("/station/inputs"),
        Topic::<StepOutput>::new("/station/outputs"),
        Topic::<Health>::new("/link/statistics"),
        Topic::<Health>::new("/pad/samples"),
    );
    let mut session = Session::new();
    let mut channels: Vec<u8> = Vec::with_capacity(settings.chunks + 1);
    let mut table = Table::new(settings.chunks / settings.every + 2, settings.model);
    let mut in_chunk = 0u8;
    let mut events_in_chunk = false;
    while channels.len() < settings.chunks {
        let messages = session.next();
        let time = MessageTime::at(START_UNIX_NS + messages.time_ns);
        recorder.record_waiting(&topics.0, &messages.sensors, time);
        recorder.record_waiting(&topics.1, &messages.truth, time);
        recorder.record_waiting(&topics.2, &messages.input, time);
        recorder.record_waiting(&topics.3, &messages.output, time);
        in_chunk = in_chunk.max(4);
        if let Some(health) = &messages.health {
            recorder.record_waiting(&topics.4, health, time);
            recorder.record_waiting(&topics.5, health, time);
            in_chunk = 6;
        }
        if let Some(text) = &messages.event {
            recorder.try_log(LogLevel::Info, "heap", text);
            events_in_chunk = true;
        }
        if messages.chunk_ends {
            recorder.mark_key_event();
            channels.push(in_chunk + u8::from(events_in_chunk));
            in_chunk = 0;
            events_in_chunk = false;
        }
        if messages.chunk_ends || !settings.burst {
            wait_for_thread(&recorder, channels.len() as u64)?;
        }
        if messages.chunk_ends && sample_due(channels.len(), settings.every) {
            table.sample(channels.len(), &channels);
        }
    }
    if settings.exit_unfinished {
        // Everything live now is reported as leaked by a heap profiler run around this example, with
        // where it was allocated.
        let _ = std::fs::remove_file(path);
        std::process::exit(0);
    }
    let report = recorder.finish()?;
    println!(
        "finished: {} messages, {} chunk closes; live heap after finish {} B ({:+} B from the baseline)",
        report.messages_written,
        report.stats.flushes,
        live_bytes(),
        live_bytes() - table.baseline_live()
    );
    println!("slope: {:.1} B of live heap per chunk", table.slope());
    Ok(())
}

/// Wait until the recorder thread has written everything and closed `chunks` chunks. After every step, as
/// live, where the thread has written a step's messages long before the next (12 ms), so the buffer pool
/// stays at a step's worth; `--burst` waits only once a chunk.
fn wait_for_thread(recorder: &Recorder, chunks: u64) -> Result<(), Box<dyn Error>> {
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let stats = recorder.stats();
        if stats.written + stats.rejected >= stats.queued && stats.flushes >= chunks {
            return Ok(());
        }
        if Instant::now() > deadline {
            return Err(format!("the recorder thread did not catch up: {stats:?}").into());
        }
        std::thread::yield_now();
    }
}

fn channel<T: JsonSchema>(writer: &mut Writer<BufWriter<File>>, topic: &str) -> Result<u16, Box<dyn Error>> {
    let schema = serde_json::to_vec(&schemars::schema_for!(T))?;
    let schema_id = writer.add_schema(&T::schema_name(), "jsonschema", &schema)?;
    Ok(writer.add_channel(schema_id, topic, "json", &BTreeMap::new())?)
}

/// Straight into `mcap::Writer` with the recorder's settings, to tell the writer's share from the
/// recorder's own.
fn run_writer(settings: &Settings, path: &Path) -> Result<(), Box<dyn Error>> {
    let options = WriteOptions::new()
        .compression(Some(Compression::Zstd))
        .compression_level(RecorderOptions::default().compression_level)
        .compression_threads(0)
        .chunk_size(Some(RecorderOptions::default().chunk_size))
        .profile("");
    let mut writer =
        Writer::with_options(BufWriter::with_capacity(256 * 1024, File::create(path)?), options)?;
    let ids = [
        channel::<SensorFrame>(&mut writer, "/robot/sensors")?,
        channel::<Truth>(&mut writer, "/sim/ground_truth")?,
        channel::<StepInput>(&mut writer, "/station/inputs")?,
        channel::<StepOutput>(&mut writer, "/station/outputs")?,
        channel::<Health>(&mut writer, "/link/statistics")?,
        channel::<Health>(&mut writer, "/pad/samples")?,
    ];
    let mut buffer = Vec::with_capacity(4096);
    let mut write = |writer: &mut Writer<BufWriter<File>>, id: u16, time: u64, message: &dyn Json| {
        buffer.clear();
        message.write_json(&mut buffer)?;
        let header = MessageHeader {
            channel_id: id,
            sequence: 0,
            log_time: time,
            publish_time: time,
        };
        writer.write_to_known_channel(&header, &buffer)?;
        Ok::<(), Box<dyn Error>>(())
    };
    let mut session = Session::new();
    let mut channels: Vec<u8> = Vec::with_capacity(settings.chunks + 1);
    let mut table = Table::new(settings.chunks / settings.every + 2, settings.model);
    let mut in_chunk = 0u8;
    while channels.len() < settings.chunks {
        let messages = session.next();
        let time = START_UNIX_NS + messages.time_ns;
        write(&mut writer, ids[0], time, &messages.sensors)?;
        write(&mut writer, ids[1], time, &messages.truth)?;
        write(&mut writer, ids[2], time, &messages.input)?;
        write(&mut writer, ids[3], time, &messages.output)?;
        in_chunk = in_chunk.max(4);
        if let Some(health) = &messages.health {
            write(&mut writer, ids[4], time, health)?;
            write(&mut writer, ids[5], time, health)?;
            in_chunk = 6;
        }
        if messages.chunk_ends {
            writer.flush()?;
            channels.push(in_chunk);
            in_chunk = 0;
            if sample_due(channels.len(), settings.every) {
                table.sample(channels.len(), &channels);
            }
        }
    }
    let summary = writer.finish()?;
    println!(
        "finished: {} chunks in the summary; live heap before dropping the writer {:+} B from the baseline",
        summary.chunk_indexes.len(),
        live_bytes() - table.baseline_live()
    );
    drop(summary);
    drop(writer);
    println!(
        "after dropping the writer: {:+} B from the baseline",
        live_bytes() - table.baseline_live()
    );
    println!("slope: {:.1} B of live heap per chunk", table.slope());
    Ok(())
}
