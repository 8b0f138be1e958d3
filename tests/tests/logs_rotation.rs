//! A long session split into parts, recorded by the station's own recorder and read by an independent
//! reader: Python's `mcap` (`tests/python/check_parts.py`) opens every part on its own and finds each
//! complete (summary, schemas for its channels, one session id), and the parts' sensor frames concatenate to
//! the unbroken sequence the walk produced, with nothing repeated at a boundary. `station logs info` on the
//! session's name reads the parts as one.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use logs::{LogIndex, RecorderOptions, Rotation};
use station::lockstep::walk::{NoCorrection, WalkPlan, run_walk};
use station::lockstep::{LockstepConfig, LockstepRecorder};
use station::setup::{WalkChoice, station_config};

struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A 7 s lockstep walk recorded in parts of 2 s.
fn record_split_walk(path: &Path) {
    assert!(
        session::record::set_recording_options(RecorderOptions {
            rotation: Rotation {
                max_bytes: None,
                max_duration: Some(Duration::from_secs(2)),
            },
            ..RecorderOptions::default()
        }),
        "the recorder settings are set once per process"
    );
    let station = station_config(&WalkChoice::Gait).expect("station config");
    let config = LockstepConfig {
        sim: sim::SimConfig::default(),
        executor: Default::default(),
        station,
    };
    let session = logs::SessionInfo::new("lockstep", "sim");
    let recorder = LockstepRecorder::create(path, &session, &config.station).expect("recorder");
    run_walk(
        config,
        &WalkPlan::for_duration(Duration::from_secs(7)),
        Some(recorder),
        &mut NoCorrection,
    )
    .expect("walk");
}

#[test]
fn split_session_parts_stand_alone_and_concatenate_to_the_unbroken_sequence() {
    let directory = TempDir(std::env::temp_dir().join(format!("logs-rotation-{}", std::process::id())));
    let _ = std::fs::remove_dir_all(&directory.0);
    std::fs::create_dir_all(&directory.0).expect("temp dir");
    let path = directory.0.join("walk.mcap");
    record_split_walk(&path);
    let parts = logs::session_parts(&path).expect("parts");
    let expected: Vec<PathBuf> = (1..=4).map(|index| logs::part_path(&path, index)).collect();
    assert_eq!(parts, expected, "7 s in parts of 2 s");

    // The session as one, in Rust: every sensor frame, in order, each sequence once.
    let mut index = LogIndex::open(&path).expect("open the session");
    let sequences: Vec<u64> = index
        .replay()
        .map(|message| message.expect("message"))
        .filter(|message| message.topic.as_ref() == "/robot/sensors")
        .map(|message| message.decode::<protocol::SensorFrame>().expect("frame").sequence)
        .collect();
    let first = sequences[0];
    assert_eq!(
        sequences,
        (first..first + sequences.len() as u64).collect::<Vec<_>>(),
        "the frames run on without a hole or a repeat"
    );
    assert!(sequences.len() > 500, "{} frames", sequences.len());

    // Each part on its own, and all of them in a row, in Python.
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("python/check_parts.py");
    let output = Command::new("python3")
        .arg(&script)
        .args(["--counter", "/robot/sensors", "sequence"])
        .args(&parts)
        .output()
        .expect("python3 must be installed (./x test installs ci/requirements.txt)");
    let text = String::from_utf8_lossy(&output.stdout);
    assert!(
        output.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let report: serde_json::Value = serde_json::from_str(text.trim()).expect("one JSON line");
    let python: Vec<u64> = report["counts"]
        .as_array()
        .expect("counts")
        .iter()
        .map(|count| count.as_u64().expect("sequence"))
        .collect();
    assert_eq!(
        python, sequences,
        "Python reads the same unbroken sequence from the parts"
    );
    let per_part = report["parts"].as_array().expect("parts");
    assert_eq!(per_part.len(), 4);
    assert!(
        per_part.iter().all(|part| part["messages"].as_u64() > Some(0)),
        "{report}"
    );

    // The station's tool on the session's name.
    let info = Command::new(tests::binary("station").expect("station binary"))
        .args(["logs", "info", "--json"])
        .arg(&path)
        .output()
        .expect("station logs info");
    assert!(info.status.success(), "{}", String::from_utf8_lossy(&info.stderr));
    let info: serde_json::Value = serde_json::from_slice(&info.stdout).expect("info JSON");
    assert_eq!(info["parts"].as_array().map(Vec::len), Some(4), "{info}");
    let sensors = info["topics"]
        .as_array()
        .and_then(|topics| topics.iter().find(|topic| topic["topic"] == "/robot/sensors"))
        .expect("sensors topic");
    assert_eq!(sensors["messages"].as_u64(), Some(sequences.len() as u64));
    assert_eq!(sensors["gap_count"].as_u64(), Some(0), "no gap at a boundary");
}
