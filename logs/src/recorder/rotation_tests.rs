//! Rotation and retention: a session split by duration and by size reads back whole, each part on its own
//! is complete, and retention deletes the oldest parts and says so on `/events`.

use std::path::PathBuf;
use std::time::Duration;

use schemars::JsonSchema;
use serde::Serialize;

use super::*;
use crate::clock::VirtualClock;
use crate::parts::part_path;
use crate::reader::LogIndex;

#[derive(Serialize, JsonSchema)]
struct Counter {
    count: u64,
}

struct Scratch(PathBuf);

impl Scratch {
    fn new(name: &str) -> Scratch {
        let path = std::env::temp_dir().join(format!("logs-rotation-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).expect("scratch directory");
        Scratch(path)
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Record `messages` counters 10 ms apart on a virtual clock, with a loaded file, and finish.
fn record(path: &Path, options: RecorderOptions, messages: u64) -> FinishReport {
    let clock = VirtualClock::new();
    let recorder =
        Recorder::create(path, &SessionInfo::new("test", "sim"), options, clock.clone()).expect("create");
    recorder
        .record_loaded_file(&LoadedFile {
            kind: "parameters".into(),
            name: "gait.toml".into(),
            media_type: "application/toml".into(),
            bytes: b"step = 0.04\n".to_vec(),
        })
        .expect("loaded file");
    let topic = Topic::<Counter>::new("/counter");
    for count in 0..messages {
        clock.set_elapsed(Duration::from_millis(10 * count));
        let time = MessageTime::at(recorder.now_unix_ns());
        assert_eq!(
            recorder.record_waiting(&topic, &Counter { count }, time),
            Recorded::Queued
        );
    }
    recorder.finish().expect("finish")
}

fn counts(index: &mut LogIndex) -> Vec<u64> {
    index
        .replay()
        .map(|message| message.expect("message"))
        .filter(|message| message.topic.as_ref() == "/counter")
        .map(|message| {
            let value: serde_json::Value = message.decode().expect("json");
            value["count"].as_u64().expect("count")
        })
        .collect()
}

#[test]
fn a_session_split_by_duration_reads_back_whole_and_each_part_stands_alone() {
    let scratch = Scratch::new("duration");
    let path = scratch.0.join("run.mcap");
    let options = RecorderOptions {
        rotation: Rotation {
            max_bytes: None,
            max_duration: Some(Duration::from_secs(1)),
        },
        ..RecorderOptions::default()
    };
    // 3.5 s at 100 Hz: parts of 1 s each, the last one half full.
    let report = record(&path, options, 350);
    let expected: Vec<PathBuf> = (1..=4).map(|index| part_path(&path, index)).collect();
    assert_eq!(report.parts, expected);
    assert_eq!(report.path, expected[0]);
    assert_eq!(report.messages_written, 350);
    assert!(
        !path.exists(),
        "the first part is renamed, not left under the session's name"
    );
    let mut session_ids = Vec::new();
    for (number, part) in expected.iter().enumerate() {
        let mut index = LogIndex::open_file(part).expect("each part is finished");
        let part_counts = counts(&mut index);
        assert_eq!(
            part_counts.len(),
            if number < 3 { 100 } else { 50 },
            "{}",
            part.display()
        );
        assert_eq!(
            part_counts[0],
            100 * number as u64,
            "a part starts where the last ended"
        );
        let info = crate::reader::info_file(part).expect("info");
        let metadata = |name: &str| {
            info.metadata
                .iter()
                .find(|entry| entry.name == name)
                .map(|entry| entry.values.clone())
                .unwrap_or_else(|| panic!("no {name} record in {}", part.display()))
        };
        session_ids.push(metadata("session")["session_id"].clone());
        assert_eq!(metadata("loaded_file")["name"], "gait.toml");
        assert_eq!(metadata("recorder")["part"], (number + 1).to_string());
        assert_eq!(info.attachments.len(), 1, "the attachment is in every part");
        assert!(
            info.start_unix_ns >= crate::clock::FIXED_EPOCH_UNIX_NS,
            "no 1970 timeline"
        );
    }
    assert!(
        session_ids
            .iter()
            .all(|id| *id == session_ids[0] && id.len() == 16)
    );
    // One session, opened by its name, a part, or its directory.
    for name in [path.clone(), expected[2].clone(), scratch.0.clone()] {
        let mut index = LogIndex::open(&name).expect("the session opens as one");
        assert_eq!(
            counts(&mut index),
            (0..350).collect::<Vec<_>>(),
            "{}",
            name.display()
        );
        assert_eq!(index.message_count(), 350);
        let info = crate::reader::info(&name).expect("info of the session");
        assert_eq!(info.parts, expected);
        assert_eq!(info.messages, 350);
        let counter = info
            .topics
            .iter()
            .find(|topic| topic.topic == "/counter")
            .expect("topic");
        assert_eq!(
            (counter.messages, counter.gap_count),
            (350, 0),
            "no gap at the boundaries"
        );
        assert!((counter.last_s - 3.49).abs() < 1e-9, "{}", counter.last_s);
    }
}

#[test]
fn a_session_split_by_size_and_kept_to_two_parts_logs_each_deletion() {
    let scratch = Scratch::new("retention");
    let path = scratch.0.join("long.mcap");
    let options = RecorderOptions {
        // Small chunks so the size is seen often.
        chunk_size: 4 * 1024,
        rotation: Rotation {
            max_bytes: Some(16 * 1024),
            max_duration: None,
        },
        retention: Retention {
            max_total_bytes: None,
            max_parts: Some(2),
        },
        ..RecorderOptions::default()
    };
    let report = record(&path, options, 6_000);
    assert_eq!(report.parts.len(), 2, "{:?}", report.parts);
    assert!(!report.deleted_parts.is_empty());
    let written = report.deleted_parts.len() + report.parts.len();
    assert_eq!(report.parts[1], part_path(&path, written as u32));
    for deleted in &report.deleted_parts {
        assert!(!deleted.exists(), "{}", deleted.display());
    }
    let info = crate::reader::info(&path).expect("what is left opens as one session");
    let deletions: Vec<&str> = info
        .events
        .iter()
        .filter(|event| event.name == "recorder")
        .map(|event| event.message.as_str())
        .collect();
    // Each deletion is told in the part that was being written; the events of deleted parts went with
    // them, so the last two parts tell of the two deletions before them.
    let last = written as u32;
    let expected: Vec<String> = [last - 3, last - 2]
        .iter()
        .map(|part| format!("retention deleted long-part{part:04}.mcap ("))
        .collect();
    assert_eq!(deletions.len(), 2, "{deletions:?}");
    for (text, start) in deletions.iter().zip(&expected) {
        assert!(
            text.starts_with(start.as_str()) && text.ends_with("to keep it within 2 parts"),
            "{deletions:?}"
        );
    }
    // What is left is the end of the session, unbroken.
    let mut index = LogIndex::open(&path).expect("open");
    let left = counts(&mut index);
    let first = left[0];
    assert_eq!(left, (first..6_000).collect::<Vec<_>>());
}

#[test]
fn sessions_within_the_limits_stay_one_plain_file() {
    let scratch = Scratch::new("short");
    let path = scratch.0.join("short.mcap");
    let report = record(&path, RecorderOptions::default(), 100);
    assert_eq!(report.parts, vec![path.clone()]);
    assert!(path.exists());
    let info = crate::reader::info(&path).expect("info");
    let recorder = info
        .metadata
        .iter()
        .find(|entry| entry.name == "recorder")
        .expect("recorder");
    assert_eq!(recorder.values["messages_written"], "100");
    assert_eq!(recorder.values["part"], "1");
}

fn window() -> crate::reader::Window {
    crate::reader::Window {
        from_s: Some(0.5),
        to_s: Some(2.5),
    }
}

#[test]
fn a_cut_across_part_boundaries_takes_the_window_from_every_part() {
    let scratch = Scratch::new("cut");
    let path = scratch.0.join("run.mcap");
    let options = RecorderOptions {
        rotation: Rotation {
            max_bytes: None,
            max_duration: Some(Duration::from_secs(1)),
        },
        ..RecorderOptions::default()
    };
    record(&path, options, 350);
    let out = scratch.0.join("window.mcap");
    // Refused: an output that is one of the session's parts.
    let refused = crate::reader::cut(&path, window(), &part_path(&path, 2));
    assert!(refused.is_err_and(|error| error.is_bad_arguments()));
    crate::reader::cut(&path, window(), &out).expect("cut");
    let mut index = LogIndex::open(&out).expect("open the cut");
    assert_eq!(counts(&mut index), (50..250).collect::<Vec<_>>());
}

#[derive(Serialize, JsonSchema)]
struct Description {
    data: String,
}

#[test]
fn a_latched_topic_is_repeated_at_the_start_of_every_part_and_a_plain_one_is_not() {
    let scratch = Scratch::new("latched");
    let path = scratch.0.join("run.mcap");
    let options = RecorderOptions {
        rotation: Rotation {
            max_bytes: None,
            max_duration: Some(Duration::from_secs(1)),
        },
        ..RecorderOptions::default()
    };
    let clock = VirtualClock::new();
    let recorder =
        Recorder::create(&path, &SessionInfo::new("test", "sim"), options, clock.clone()).expect("create");
    let latched = Topic::<Description>::latched("/description");
    let plain = Topic::<Description>::new("/once");
    let start = MessageTime::at(recorder.now_unix_ns());
    for (topic, data) in [(&latched, "<robot/>"), (&plain, "once")] {
        let message = Description { data: data.into() };
        assert_eq!(recorder.record_waiting(topic, &message, start), Recorded::Queued);
    }
    let counter = Topic::<Counter>::new("/counter");
    for count in 0..350 {
        clock.set_elapsed(Duration::from_millis(10 * count));
        let time = MessageTime::at(recorder.now_unix_ns());
        assert_eq!(
            recorder.record_waiting(&counter, &Counter { count }, time),
            Recorded::Queued
        );
    }
    let report = recorder.finish().expect("finish");
    assert_eq!(report.parts.len(), 4);
    for (number, part) in report.parts.iter().enumerate() {
        let mut index = LogIndex::open_file(part).expect("part");
        let messages: Vec<_> = index.replay().map(|message| message.expect("message")).collect();
        let on = |name: &str| {
            messages
                .iter()
                .filter(|message| message.topic.as_ref() == name)
                .count()
        };
        assert_eq!(on("/description"), 1, "the description is in {}", part.display());
        assert_eq!(
            on("/once"),
            usize::from(number == 0),
            "a plain topic is not repeated"
        );
        let first = messages.first().expect("a message");
        assert_eq!(first.topic.as_ref(), "/description", "the repeat opens the part");
        let description: serde_json::Value = first.decode().expect("json");
        assert_eq!(description["data"], "<robot/>");
        let first_counter = messages
            .iter()
            .find(|message| message.topic.as_ref() == "/counter")
            .expect("a counter");
        assert_eq!(
            first.log_time_unix_ns, first_counter.log_time_unix_ns,
            "the repeat carries the part's start, so the timeline does not reach back"
        );
    }
}
