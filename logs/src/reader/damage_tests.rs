//! Damaged files never panic a reader: truncations and byte flips of a real log through every entry point
//! (scan, info, check, recover, open and seek).

use std::path::PathBuf;
use std::time::Duration;

use proptest::prelude::*;

use super::*;
use crate::clock::VirtualClock;
use crate::recorder::{MessageTime, Recorder, RecorderOptions};
use crate::session::SessionInfo;
use crate::topic::Topic;

fn valid_log() -> Vec<u8> {
    let directory = std::env::temp_dir().join(format!("logs-damage-{}", std::process::id()));
    std::fs::create_dir_all(&directory).expect("dir");
    let path = directory.join(format!("valid-{:?}.mcap", std::thread::current().id()));
    let _ = std::fs::remove_file(&path);
    let clock = VirtualClock::new();
    let options = RecorderOptions {
        chunk_size: 2 * 1024,
        ..RecorderOptions::default()
    };
    let recorder =
        Recorder::create(&path, &SessionInfo::new("test", "sim"), options, clock.clone()).expect("create");
    let topic = Topic::<protocol::SensorFrame>::new("/robot/sensors");
    for sequence in 0..40_u64 {
        clock.advance(Duration::from_millis(12));
        let frame = protocol::SensorFrame {
            sequence,
            ..protocol::SensorFrame::default()
        };
        recorder.record_waiting(&topic, &frame, MessageTime::at(recorder.now_unix_ns()));
    }
    recorder.finish().expect("finish");
    let bytes = std::fs::read(&path).expect("read");
    let _ = std::fs::remove_file(&path);
    bytes
}

fn exercise(bytes: &[u8], name: &str) {
    let directory = std::env::temp_dir().join(format!("logs-damage-{}", std::process::id()));
    std::fs::create_dir_all(&directory).expect("dir");
    let path: PathBuf = directory.join(format!("{name}.mcap"));
    std::fs::write(&path, bytes).expect("write");
    let _ = info(&path);
    let _ = check(&path);
    let output = directory.join(format!("{name}.out.mcap"));
    let _ = std::fs::remove_file(&output);
    let _ = recover(&path, &output);
    if let Ok(mut index) = LogIndex::open(&path) {
        let start = index.start_unix_ns();
        let _ = index.messages_between(start, start.saturating_add(200_000_000));
        let _ = index.latest_at("/robot/sensors", start.saturating_add(100_000_000));
        let _ = index.replay().take(100).count();
    }
    let _ = std::fs::remove_file(&path);
    let _ = std::fs::remove_file(directory.join(format!("{name}.out.mcap")));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn truncated_and_flipped_logs_never_panic(
        cut in 0.0_f64..1.0,
        flips in proptest::collection::vec((0.0_f64..1.0, any::<u8>()), 0..6),
    ) {
        let mut bytes = valid_log();
        let keep = ((bytes.len() as f64) * cut) as usize;
        for (position, value) in &flips {
            let at = ((bytes.len() as f64) * position) as usize;
            if let Some(byte) = bytes.get_mut(at) {
                *byte ^= value | 1;
            }
        }
        exercise(&bytes, "flipped");
        bytes.truncate(keep.max(1));
        exercise(&bytes, "truncated");
    }
}

/// `fuzz/regressions/mcap_read/footer_length_schema_name`: a finished file whose footer claims 21 bytes
/// instead of 20 and whose summary holds a schema whose name claims 2.5 GB. mcap's summary reader ignores
/// the footer's length, so the guard must not skip the summary for it; before it checked, binrw reserved
/// the 2.5 GB (an abort under a 2 GiB address-space cap). Every reader now refuses the file, naming the
/// field.
#[test]
fn a_footer_of_the_wrong_length_does_not_let_a_huge_schema_name_through() {
    let bytes = include_bytes!("../../../fuzz/regressions/mcap_read/footer_length_schema_name");
    let directory = std::env::temp_dir().join(format!("logs-footer-{}", std::process::id()));
    std::fs::create_dir_all(&directory).expect("dir");
    let path = directory.join("crafted.mcap");
    std::fs::write(&path, bytes).expect("write");
    let refused = LogIndex::open(&path).err().expect("refused").to_string();
    assert!(
        refused.contains("Unfinished") || refused.contains("not finished"),
        "{refused}"
    );
    let checked = check(&path).expect("check reports, not fails");
    assert!(!checked.finished && !checked.problems.is_empty(), "{checked:?}");
    let summary = info(&path).expect("info scans the data section instead");
    assert!(!summary.finished);
    let _ = std::fs::remove_dir_all(&directory);
}
