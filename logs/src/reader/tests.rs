//! Reader tests on files written by the real recorder: info, check, recover, export, cut, seek, replay and
//! start-up recovery.

use std::path::{Path, PathBuf};
use std::time::Duration;

use super::*;
use crate::clock::{FIXED_EPOCH_UNIX_NS, VirtualClock};
use crate::event::LogLevel;
use crate::recorder::{MessageTime, Recorder, RecorderOptions};
use crate::session::SessionInfo;
use crate::topic::Topic;

struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> TempDir {
        let path = std::env::temp_dir().join(format!("logs-reader-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).expect("temp dir");
        TempDir(path)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[derive(serde::Serialize, serde::Deserialize, schemars::JsonSchema, Debug, PartialEq)]
struct Sample {
    value: f64,
    label: String,
}

const MS: u64 = 1_000_000;

/// 10 s at 100 Hz on `/samples` with a 2 s hole from 4 s to 6 s, 1 Hz on `/slow`, two events.
fn write_log(path: &Path) {
    let clock = VirtualClock::new();
    let recorder = Recorder::create(
        path,
        &SessionInfo::new("lockstep", "sim").with_seed(3),
        // Small chunks, so seeking and torn tails involve several of them.
        RecorderOptions {
            chunk_size: 8 * 1024,
            ..RecorderOptions::default()
        },
        clock.clone(),
    )
    .expect("create");
    let samples = Topic::<Sample>::new("/samples");
    let slow = Topic::<u32>::new("/slow");
    for step in 0..1_000_u64 {
        let time = FIXED_EPOCH_UNIX_NS + step * 10 * MS;
        clock.set_elapsed(Duration::from_nanos(step * 10 * MS));
        if !(400..600).contains(&step) {
            let sample = Sample {
                value: step as f64 * 0.5,
                label: format!("s{step}"),
            };
            recorder.record_waiting(&samples, &sample, MessageTime::sample(time, time - MS, step));
        }
        if step % 100 == 0 {
            recorder.record_waiting(&slow, &(step as u32), MessageTime::at(time));
        }
        if step == 250 {
            recorder.try_log(LogLevel::Error, "agent", "fall");
        }
        if step == 700 {
            recorder.try_log(LogLevel::Info, "operator", "re-armed");
        }
    }
    recorder.finish().expect("finish");
}

#[test]
fn info_reports_topics_rates_gaps_events_and_metadata() {
    let directory = TempDir::new("info");
    let path = directory.0.join("a.mcap");
    write_log(&path);
    let report = info(&path).expect("info");
    assert!(report.finished);
    assert_eq!(report.messages, 800 + 10 + 2);
    assert!((report.duration_s - 9.99).abs() < 1e-6, "{}", report.duration_s);
    let samples = report
        .topics
        .iter()
        .find(|topic| topic.topic == "/samples")
        .expect("samples");
    assert_eq!(samples.messages, 800);
    assert_eq!(samples.schema, "Sample");
    assert_eq!(samples.gap_count, 1);
    assert!((samples.gaps[0].after_s - 3.99).abs() < 1e-6);
    assert!((samples.gaps[0].length_s - 2.01).abs() < 1e-6);
    let events: Vec<_> = report.events.iter().map(|event| event.message.as_str()).collect();
    assert_eq!(events, ["fall", "re-armed"]);
    assert_eq!(report.events[0].level, "ERROR");
    assert!((report.events[0].time_s - 2.5).abs() < 1e-6);
    let session = report
        .metadata
        .iter()
        .find(|entry| entry.name == "session")
        .expect("session metadata");
    assert_eq!(session.values["seed"], "3");
    assert!(report.to_string().contains("/samples"));
    let json = serde_json::to_value(&report).expect("json");
    assert_eq!(json["finished"], true);
    assert!(check(&path).expect("check").is_ok());
}

/// Copy `path` as it is while the recorder is still writing: what `kill -9` leaves behind.
fn unfinished_copy(directory: &Path) -> (PathBuf, u64) {
    let clock = VirtualClock::new();
    let live = directory.join("live.mcap");
    let options = RecorderOptions {
        flush_interval: Duration::from_millis(20),
        ..RecorderOptions::default()
    };
    let recorder =
        Recorder::create(&live, &SessionInfo::new("live", "sim"), options, clock.clone()).expect("create");
    let topic = Topic::<u32>::new("/count");
    for value in 0..300_u32 {
        clock.advance(Duration::from_millis(10));
        recorder.record_waiting(&topic, &value, MessageTime::at(recorder.now_unix_ns()));
    }
    std::thread::sleep(Duration::from_millis(200));
    let snapshot = directory.join("crashed.mcap");
    std::fs::copy(&live, &snapshot).expect("copy");
    recorder.finish().expect("finish");
    (snapshot, 300)
}

#[test]
fn an_unfinished_file_is_reported_recovered_and_then_sound() {
    let directory = TempDir::new("recover");
    let (crashed, written) = unfinished_copy(&directory.0);
    assert!(!is_finished(&crashed));
    let before = info(&crashed).expect("info on unfinished");
    assert!(!before.finished);
    assert!(before.needs_recovery.is_some());
    assert!(!check(&crashed).expect("check").is_ok());
    assert!(matches!(
        LogIndex::open(&crashed),
        Err(crate::LogsError::Unfinished { .. })
    ));

    let output = default_recovery_path(&crashed);
    let report = recover(&crashed, &output).expect("recover");
    assert_eq!(report.messages_recovered, written);
    assert!(!report.input_was_finished);
    assert!(is_finished(&output));
    assert!(check(&output).expect("check").is_ok(), "{:?}", check(&output));
    let mut index = LogIndex::open(&output).expect("open recovered");
    assert_eq!(index.message_count(), written);
    let values: Vec<u32> = index
        .replay()
        .map(|message| message.expect("message").decode::<u32>().expect("decode"))
        .collect();
    assert_eq!(values, (0..300).collect::<Vec<u32>>());
}

#[test]
fn a_torn_tail_loses_only_the_torn_chunk() {
    let directory = TempDir::new("torn");
    let path = directory.0.join("a.mcap");
    write_log(&path);
    let bytes = std::fs::read(&path).expect("read");
    // Cut in the middle of the data: everything before the torn chunk must come back.
    let torn = directory.0.join("torn.mcap");
    std::fs::write(&torn, &bytes[..bytes.len() / 2]).expect("write");
    let output = directory.0.join("torn.recovered.mcap");
    let report = recover(&torn, &output).expect("recover");
    assert!(report.bytes_lost > 0);
    assert!(
        report.messages_recovered > 100 && report.messages_recovered < 812,
        "{report}"
    );
    assert!(check(&output).expect("check").is_ok());
    // Garbage is not a crash, and not "recovered" either: it is named as not MCAP, and nothing is written.
    let garbage = directory.0.join("garbage.mcap");
    std::fs::write(&garbage, b"not an mcap file at all").expect("write");
    let garbage_out = directory.0.join("garbage.out.mcap");
    let refused = recover(&garbage, &garbage_out).unwrap_err();
    assert!(matches!(refused, crate::LogsError::NotMcap { .. }), "{refused}");
    assert_eq!(
        refused.to_string(),
        format!("{}: not an MCAP file", garbage.display())
    );
    assert!(!garbage_out.exists());
    for error in [
        info(&garbage).unwrap_err(),
        check(&garbage).unwrap_err(),
        LogIndex::open(&garbage).err().expect("open garbage"),
    ] {
        assert!(matches!(error, crate::LogsError::NotMcap { .. }), "{error}");
    }
    // The magic alone is an MCAP file that was never finished, not a foreign one.
    let magic_only = directory.0.join("magic.mcap");
    std::fs::write(&magic_only, mcap::MAGIC).expect("write");
    assert!(info(&magic_only).expect("info").needs_recovery.is_some());
}

/// The summary's chunk indexes and statistics of `path`, read with `mcap` directly.
fn chunk_times(path: &Path) -> (Vec<(u64, u64)>, u64) {
    let bytes = std::fs::read(path).expect("read");
    let summary = mcap::Summary::read(&bytes).expect("summary").expect("finished");
    let chunks = summary
        .chunk_indexes
        .iter()
        .map(|chunk| (chunk.message_start_time, chunk.message_end_time))
        .collect();
    (chunks, summary.stats.expect("statistics").message_start_time)
}

#[test]
fn cut_and_recovered_files_have_no_chunk_before_their_first_message() {
    let directory = TempDir::new("timeline");
    let path = directory.0.join("a.mcap");
    write_log(&path);
    let output = directory.0.join("cut.mcap");
    let window = Window {
        from_s: Some(2.0),
        to_s: Some(3.0),
    };
    cut(&path, window, &output).expect("cut");
    let recovered = directory.0.join("recovered.mcap");
    recover(&path, &recovered).expect("recover");
    for (file, first) in [
        (&output, FIXED_EPOCH_UNIX_NS + 2_000 * MS),
        (&recovered, FIXED_EPOCH_UNIX_NS),
    ] {
        let (chunks, statistics_start) = chunk_times(file);
        assert!(!chunks.is_empty());
        for (start, end) in chunks {
            assert!(
                start >= first && end >= start,
                "{}: chunk {start}..{end}",
                file.display()
            );
        }
        assert_eq!(statistics_start, first, "{}", file.display());
    }
}

#[test]
fn seeking_windows_topics_and_latest_values() {
    let directory = TempDir::new("seek");
    let path = directory.0.join("a.mcap");
    write_log(&path);
    let mut index = LogIndex::open(&path).expect("open");
    let start = index.start_unix_ns();
    assert_eq!(start, FIXED_EPOCH_UNIX_NS);
    let window = index
        .messages_between(start + 1_000 * MS, start + 1_100 * MS)
        .expect("window");
    // 10 samples and one slow message in [1.0 s, 1.1 s).
    assert_eq!(window.len(), 11);
    assert!(
        window
            .windows(2)
            .all(|pair| pair[0].log_time_unix_ns <= pair[1].log_time_unix_ns)
    );
    let samples = index
        .topic_between("/samples", start, start + 100 * MS)
        .expect("topic");
    assert_eq!(samples.len(), 10);
    let first: Sample = samples[0].decode().expect("decode");
    assert_eq!(first.label, "s0");
    assert_eq!(samples[3].sequence, 3);
    assert_eq!(samples[3].publish_time_unix_ns, samples[3].log_time_unix_ns - MS);
    // In the hole, the latest sample is the last one before it.
    let latest = index
        .latest_at("/samples", start + 5_000 * MS)
        .expect("latest")
        .expect("a sample before the hole");
    assert_eq!(latest.decode::<Sample>().expect("decode").label, "s399");
    assert!(index.latest_at("/samples", start - 1).expect("latest").is_none());
    assert!(index.topic_between("/nothing", 0, u64::MAX).is_err());
    let replayed = index.replay().count();
    assert_eq!(replayed, 812);
}

#[test]
fn export_writes_jsonl_and_flattened_csv_in_a_window() {
    let directory = TempDir::new("export");
    let path = directory.0.join("a.mcap");
    write_log(&path);
    let window = Window {
        from_s: Some(1.0),
        to_s: Some(1.05),
    };
    let mut jsonl = Vec::new();
    let rows = export(&path, "/samples", ExportFormat::JsonLines, window, &mut jsonl).expect("jsonl");
    assert_eq!(rows, 5);
    let first: serde_json::Value =
        serde_json::from_str(String::from_utf8_lossy(&jsonl).lines().next().expect("line"))
            .expect("json line");
    assert_eq!(first["message"]["label"], "s100");
    assert_eq!(first["sequence"], 100);
    let mut csv = Vec::new();
    export(&path, "/samples", ExportFormat::Csv, window, &mut csv).expect("csv");
    let text = String::from_utf8(csv).expect("utf8");
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("log_time_ns,publish_time_ns,mcap_sequence,label,value")
    );
    assert!(lines.next().expect("row").ends_with(",100,s100,50.0"), "{text}");
    assert!(export(&path, "/missing", ExportFormat::Csv, window, &mut Vec::new()).is_err());
}

#[test]
fn cut_writes_a_small_finished_file_with_the_session() {
    let directory = TempDir::new("cut");
    let path = directory.0.join("a.mcap");
    write_log(&path);
    let output = directory.0.join("cut.mcap");
    let window = Window {
        from_s: Some(2.0),
        to_s: Some(3.0),
    };
    let report = cut(&path, window, &output).expect("cut");
    assert_eq!(report.messages, 100 + 1 + 1);
    let summary = info(&output).expect("info");
    assert!(summary.finished);
    assert_eq!(summary.messages, 102);
    assert!(summary.metadata.iter().any(|entry| entry.name == "session"));
    assert!(check(&output).expect("check").is_ok());
    // Its metadata counts the cut, not the session it came from.
    let record = |name: &str| {
        summary
            .metadata
            .iter()
            .find(|entry| entry.name == name)
            .map(|entry| entry.values.clone())
    };
    let cut_record = record("cut").expect("cut record");
    assert_eq!(cut_record.get("messages").map(String::as_str), Some("102"));
    assert_eq!(cut_record.get("source_messages").map(String::as_str), Some("812"));
    assert!(record("recorder").is_none());
    assert_eq!(
        record("source_recorder").and_then(|values| values.get("messages_written").cloned()),
        Some("812".to_string())
    );
    // A second cut onto the same output is refused; with Replace it is written, never onto the input.
    assert!(matches!(
        cut(&path, window, &output),
        Err(crate::LogsError::OutputExists { .. })
    ));
    let replace = CutOptions {
        overwrite: Overwrite::Replace,
        carry: vec!["/slow".into()],
    };
    let report = cut_with(&path, window, &output, &replace).expect("replace");
    assert_eq!(
        report.carried, 0,
        "/slow has a message at the window's first time"
    );
    let later = Window {
        from_s: Some(2.05),
        to_s: Some(3.0),
    };
    let report = cut_with(&path, later, &output, &replace).expect("carry");
    assert_eq!(report.carried, 1);
    let mut index = LogIndex::open(&output).expect("open");
    let first = index.replay().next().expect("one").expect("message");
    assert_eq!(&*first.topic, "/slow");
    assert_eq!(first.decode::<u32>().expect("decode"), 200);
    assert_eq!(first.log_time_unix_ns, FIXED_EPOCH_UNIX_NS + 2_050 * MS);
    assert!(matches!(
        cut_with(&path, window, &path, &replace),
        Err(crate::LogsError::OutputIsInput { .. })
    ));
    assert_eq!(info(&path).expect("input intact").messages, 812);
}

#[test]
fn startup_recovery_finds_unfinished_files_and_leaves_live_ones() {
    let directory = TempDir::new("startup");
    let (crashed, written) = unfinished_copy(&directory.0);
    // A file still being recorded must be left alone.
    let busy = directory.0.join("busy.mcap");
    let recorder = Recorder::create(
        &busy,
        &SessionInfo::new("live", "sim"),
        RecorderOptions::default(),
        VirtualClock::new(),
    )
    .expect("create");
    let outcome = recover_unfinished_in(&directory.0).expect("startup recovery");
    assert_eq!(outcome.recovered.len(), 1, "{outcome:?}");
    assert_eq!(outcome.recovered[0].output, crashed);
    assert_eq!(outcome.recovered[0].messages_recovered, written);
    assert_eq!(outcome.in_use, std::slice::from_ref(&busy));
    assert!(is_finished(&crashed));
    let mut kept = crashed.clone().into_os_string();
    kept.push(".unfinished");
    assert!(Path::new(&kept).exists());
    assert!(outcome.to_string().contains("recovered 300 messages"));
    recorder.finish().expect("finish");
    // Nothing left to do the second time.
    let again = recover_unfinished_in(&directory.0).expect("again");
    assert!(again.recovered.is_empty() && again.failed.is_empty());
    assert!(
        recover_unfinished_in(&directory.0.join("missing"))
            .expect("missing")
            .recovered
            .is_empty()
    );
}
