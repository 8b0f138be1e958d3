//! Recorder unit tests: queueing, drops, flush policy, failing sinks, finish paths.

use std::io::{self, Cursor, Seek, SeekFrom, Write};
use std::sync::{Arc, Mutex};

use super::*;
use crate::clock::VirtualClock;
use protocol::SensorFrame;

/// An in-memory sink that can be read while the recorder writes, and can be told to fail.
#[derive(Clone, Default)]
struct SharedSink {
    bytes: Arc<Mutex<Cursor<Vec<u8>>>>,
    fail_after: Option<u64>,
}

impl SharedSink {
    fn contents(&self) -> Vec<u8> {
        self.bytes.lock().expect("sink lock").get_ref().clone()
    }
}

impl Write for SharedSink {
    fn write(&mut self, buffer: &[u8]) -> io::Result<usize> {
        let mut cursor = self.bytes.lock().expect("sink lock");
        if let Some(limit) = self.fail_after
            && cursor.position() + buffer.len() as u64 > limit
        {
            return Err(io::Error::from_raw_os_error(28)); // ENOSPC
        }
        cursor.write(buffer)
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl Seek for SharedSink {
    fn seek(&mut self, position: SeekFrom) -> io::Result<u64> {
        self.bytes.lock().expect("sink lock").seek(position)
    }
}

fn start(sink: SharedSink, options: RecorderOptions, clock: VirtualClock) -> Recorder {
    Recorder::start(
        sink,
        None,
        None,
        Path::new("memory.mcap"),
        &SessionInfo::new("test", "sim").with_seed(7),
        options,
        Arc::new(clock),
    )
    .expect("start recorder")
}

fn messages(bytes: &[u8]) -> Vec<mcap::Message<'static>> {
    mcap::MessageStream::new(bytes)
        .expect("stream")
        .collect::<Result<Vec<_>, _>>()
        .expect("messages")
}

#[test]
fn records_typed_topics_with_schemas_and_times_and_finishes() {
    let sink = SharedSink::default();
    let clock = VirtualClock::new();
    let recorder = start(sink.clone(), RecorderOptions::default(), clock.clone());
    let sensors = Topic::<SensorFrame>::new("/robot/sensors");
    for sequence in 0..10_u64 {
        clock.advance(Duration::from_millis(12));
        let frame = SensorFrame {
            sequence,
            ..SensorFrame::default()
        };
        let now = recorder.now_unix_ns();
        let time = MessageTime::sample(now, now - 1_000_000, sequence);
        assert_eq!(recorder.try_record_at(&sensors, &frame, time), Recorded::Queued);
    }
    assert_eq!(
        recorder.try_log(LogLevel::Error, "agent", "fall"),
        Recorded::Queued
    );
    let report = recorder.finish().expect("finish");
    assert_eq!(report.messages_written, 11);

    let bytes = sink.contents();
    let summary = mcap::Summary::read(&bytes)
        .expect("summary")
        .expect("finished file has a summary");
    let stats = summary.stats.expect("statistics");
    assert_eq!(stats.message_count, 11);
    let all = messages(&bytes);
    let frames: Vec<_> = all
        .iter()
        .filter(|message| message.channel.topic == "/robot/sensors")
        .collect();
    assert_eq!(frames.len(), 10);
    let schema = frames[0].channel.schema.as_ref().expect("schema");
    assert_eq!(schema.name, "SensorFrame");
    assert_eq!(schema.encoding, "jsonschema");
    assert_eq!(frames[0].channel.message_encoding, "json");
    assert_eq!(frames[3].sequence, 3);
    assert_eq!(frames[3].log_time, FIXED_EPOCH + 4 * 12_000_000);
    assert_eq!(frames[3].publish_time, frames[3].log_time - 1_000_000);
    let decoded: SensorFrame = serde_json::from_slice(&frames[9].data).expect("decode");
    assert_eq!(decoded.sequence, 9);
    let event = all
        .iter()
        .find(|message| message.channel.topic == EVENTS_TOPIC)
        .expect("event");
    assert_eq!(
        event.channel.schema.as_ref().expect("schema").name,
        "foxglove.Log"
    );
}

const FIXED_EPOCH: u64 = crate::clock::FIXED_EPOCH_UNIX_NS;

#[test]
fn a_full_queue_drops_and_counts_without_blocking() {
    // A sink slowed down by a held lock: the thread blocks on its first write, so the queue fills.
    let sink = SharedSink::default();
    let gate = sink.bytes.lock().expect("lock");
    let options = RecorderOptions {
        queue_capacity: 4,
        ..RecorderOptions::default()
    };
    // Header writing happens before the thread starts, on this thread: release the gate for it.
    drop(gate);
    let recorder = start(sink.clone(), options, VirtualClock::new());
    let topic = Topic::<u32>::new("/count");
    let gate = sink.bytes.lock().expect("lock");
    let outcomes: Vec<Recorded> = (0..50_u32)
        .map(|value| recorder.try_record(&topic, &value))
        .collect();
    drop(gate);
    let dropped = outcomes
        .iter()
        .filter(|outcome| **outcome == Recorded::DroppedQueueFull)
        .count() as u64;
    assert!(dropped >= 40, "{outcomes:?}");
    let stats = recorder.stats();
    assert_eq!(stats.dropped_queue_full, dropped);
    let report = recorder.finish().expect("finish");
    assert_eq!(report.messages_written + dropped, 50);
    assert_eq!(messages(&sink.contents()).len() as u64, report.messages_written);
}

#[test]
fn zero_based_times_are_refused() {
    let sink = SharedSink::default();
    let recorder = start(sink.clone(), RecorderOptions::default(), VirtualClock::new());
    let topic = Topic::<u32>::new("/count");
    assert_eq!(
        recorder.try_record_at(&topic, &1, MessageTime::at(12_000_000)),
        Recorded::Rejected
    );
    assert_eq!(recorder.stats().rejected, 1);
    assert_eq!(recorder.finish().expect("finish").messages_written, 0);
}

#[test]
fn one_topic_name_with_two_types_keeps_the_first() {
    let sink = SharedSink::default();
    let recorder = start(sink.clone(), RecorderOptions::default(), VirtualClock::new());
    let numbers = Topic::<u32>::new("/thing");
    let words = Topic::<String>::new("/thing");
    let same = Topic::<u32>::new("/thing");
    recorder.try_record(&numbers, &1);
    recorder.try_record(&words, &"x".to_string());
    recorder.try_record(&same, &2);
    let report = recorder.finish().expect("finish");
    assert_eq!(report.messages_written, 2);
    assert_eq!(report.stats.rejected, 1);
    let all = messages(&sink.contents());
    assert_eq!(all[0].channel.id, all[1].channel.id);
}

#[test]
fn the_open_chunk_is_closed_within_the_flush_interval() {
    let sink = SharedSink::default();
    let options = RecorderOptions {
        flush_interval: Duration::from_millis(50),
        ..RecorderOptions::default()
    };
    let recorder = start(sink.clone(), options, VirtualClock::new());
    let topic = Topic::<u32>::new("/count");
    for value in 0..5_u32 {
        recorder.try_record(&topic, &value);
    }
    // Unfinished, so read the way recovery does: without the end magic.
    let deadline = std::time::Instant::now() + Duration::from_secs(5);
    let mut readable = 0;
    while std::time::Instant::now() < deadline && readable < 5 {
        std::thread::sleep(Duration::from_millis(20));
        let bytes = sink.contents();
        readable = mcap::MessageStream::new_with_options(&bytes, mcap::read::Options::IgnoreEndMagic.into())
            .map(|stream| stream.filter_map(Result::ok).count())
            .unwrap_or(0);
    }
    assert_eq!(readable, 5, "messages readable before finish");
    assert!(recorder.stats().flushes >= 1);
    recorder.finish().expect("finish");
}

#[test]
fn a_full_disk_raises_an_alert_and_stops_cleanly() {
    let sink = SharedSink {
        fail_after: Some(4_000),
        ..SharedSink::default()
    };
    let options = RecorderOptions {
        flush_interval: Duration::from_millis(10),
        ..RecorderOptions::default()
    };
    let recorder = start(sink, options, VirtualClock::new());
    let topic = Topic::<SensorFrame>::new("/robot/sensors");
    let deadline = std::time::Instant::now() + Duration::from_secs(5);
    while recorder.alert().is_none() && std::time::Instant::now() < deadline {
        recorder.try_record(&topic, &SensorFrame::default());
        recorder.mark_key_event();
        std::thread::sleep(Duration::from_millis(2));
    }
    let alert = recorder.alert().expect("an alert once the disk is full");
    assert!(alert.message.contains("No space left"), "{alert}");
    assert!(alert.to_string().contains("control goes on"));
    // The caller keeps going: records are refused, never blocking or panicking.
    std::thread::sleep(Duration::from_millis(50));
    assert_eq!(
        recorder.try_record(&topic, &SensorFrame::default()),
        Recorded::Stopped
    );
    assert!(matches!(
        recorder.finish(),
        Err(LogsError::Stopped { reason, .. }) if reason.contains("No space left")
    ));
}

#[test]
fn a_finish_handle_finishes_from_another_thread_and_drop_finishes_too() {
    let sink = SharedSink::default();
    let recorder = start(sink.clone(), RecorderOptions::default(), VirtualClock::new());
    let topic = Topic::<u32>::new("/count");
    recorder.try_record(&topic, &1);
    let handle = recorder.finish_handle();
    let report = std::thread::spawn(move || handle.finish_and_wait(Duration::from_secs(5)))
        .join()
        .expect("join")
        .expect("finished");
    assert_eq!(report.messages_written, 1);
    assert_eq!(recorder.try_record(&topic, &2), Recorded::Stopped);
    drop(recorder);
    assert!(mcap::Summary::read(&sink.contents()).expect("read").is_some());

    let dropped_sink = SharedSink::default();
    {
        let recorder = start(
            dropped_sink.clone(),
            RecorderOptions::default(),
            VirtualClock::new(),
        );
        recorder.try_record(&topic, &3);
    }
    let bytes = dropped_sink.contents();
    assert!(mcap::Summary::read(&bytes).expect("read").is_some());
    assert_eq!(messages(&bytes).len(), 1);
}

#[test]
fn loaded_files_become_attachments_and_hash_metadata() {
    let sink = SharedSink::default();
    let recorder = start(sink.clone(), RecorderOptions::default(), VirtualClock::new());
    let file = LoadedFile {
        kind: "policy".into(),
        name: "slope.toml".into(),
        media_type: "application/toml".into(),
        bytes: b"gain = 0.5\n".to_vec(),
    };
    recorder.record_loaded_file(&file).expect("record file");
    recorder.finish().expect("finish");
    let bytes = sink.contents();
    let summary = mcap::Summary::read(&bytes).expect("read").expect("summary");
    assert_eq!(summary.attachment_indexes.len(), 1);
    let attachment = mcap::read::attachment(&bytes, &summary.attachment_indexes[0]).expect("attachment");
    assert_eq!(attachment.name, "policy/slope.toml");
    assert_eq!(&attachment.data[..], b"gain = 0.5\n");
    let names: Vec<&str> = summary
        .metadata_indexes
        .iter()
        .map(|index| index.name.as_str())
        .collect();
    assert_eq!(names, ["session", "loaded_file", "recorder"]);
    let loaded = mcap::read::metadata(&bytes, &summary.metadata_indexes[1]).expect("metadata");
    assert_eq!(loaded.metadata["sha256"], file.sha256());
}

#[test]
fn a_file_being_recorded_is_locked() {
    let directory = std::env::temp_dir().join(format!("logs-lock-{}", std::process::id()));
    std::fs::create_dir_all(&directory).expect("dir");
    let path = directory.join("locked.mcap");
    let _ = std::fs::remove_file(&path);
    let recorder = Recorder::create(
        &path,
        &SessionInfo::new("test", "sim"),
        RecorderOptions::default(),
        VirtualClock::new(),
    )
    .expect("create");
    assert!(is_being_recorded(&path));
    recorder.finish().expect("finish");
    assert!(!is_being_recorded(&path));
    std::fs::remove_dir_all(&directory).ok();
}
