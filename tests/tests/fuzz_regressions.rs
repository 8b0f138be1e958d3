//! The fuzz seed corpora and every crash the fuzzers found, as ordinary tests.
//!
//! `seed_corpus_is_valid` builds the seeds for the wire, calibration and MCAP fuzz targets from the real
//! encoders (so the fuzzers start from inputs that pass every framing check) and checks that the files in
//! `fuzz/corpus/` are accepted by the decoders. Regenerate them with
//! `WRITE_FUZZ_CORPUS=1 cargo test -p tests --test fuzz_regressions`.
//!
//! Crash regressions: every input libFuzzer reported is kept in `fuzz/regressions/<target>/` and replayed
//! here through the same calls as its target, in a child process, because some of these bugs abort the
//! process (a failed allocation) instead of panicking. See docs/reliability.md for the runs that found them.

use std::path::{Path, PathBuf};

use calibration::file;
use calibration::gait_database::GaitDatabase;
use calibration::policy::HandTunedPolicy;
use logs::{Recorder, RecorderOptions, SessionInfo, Topic, VirtualClock};
use protocol::wire::{self, WireMessage, encode_frame};
use protocol::{
    AgentDatagram, AgentEvent, AgentMessage, Command, CommandEnvelope, Hello, HipCorrection, NackReason,
    Reply, SensorFrame, StationDatagram, StationMessage, WalkProgram, WatchdogState,
};

/// Named seed files.
type Seeds = Vec<(String, Vec<u8>)>;

fn corpus_directory(target: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/corpus")
        .join(target)
}

fn body<M: WireMessage>(message: &M) -> Vec<u8> {
    let mut bytes = Vec::new();
    wire::encode(message, &mut bytes).expect("encodes");
    // The target supplies the version byte itself in its framed mode.
    bytes.remove(0);
    bytes
}

fn with_selector(selector: u8, mut rest: Vec<u8>) -> Vec<u8> {
    rest.insert(0, selector);
    rest
}

fn hello() -> Hello {
    Hello {
        protocol_version: protocol::PROTOCOL_VERSION,
        schema_hash: protocol::schema_hash(),
        software: "seed".into(),
    }
}

fn station_messages() -> Vec<StationMessage> {
    vec![
        StationMessage::Hello(hello()),
        StationMessage::Command(CommandEnvelope {
            id: 1,
            command: Command::Arm,
            expires_at_robot_ns: CommandEnvelope::NEVER_EXPIRES,
        }),
        StationMessage::Command(CommandEnvelope {
            id: 2,
            command: Command::SetWalkProgram(WalkProgram::Stand),
            expires_at_robot_ns: CommandEnvelope::NEVER_EXPIRES,
        }),
    ]
}

fn agent_messages() -> Vec<AgentMessage> {
    vec![
        AgentMessage::Hello(hello()),
        AgentMessage::Reply(Reply::Ack { id: 1 }),
        AgentMessage::Reply(Reply::Nack {
            id: 2,
            reason: NackReason::StaleIdentifier { last: 1 },
        }),
        AgentMessage::Event(AgentEvent::Watchdog(WatchdogState::Seated)),
    ]
}

fn wire_decode_seeds() -> Seeds {
    let mut seeds = Vec::new();
    for (index, message) in station_messages().iter().enumerate() {
        seeds.push((
            format!("station_message_{index}"),
            with_selector(0, body(message)),
        ));
    }
    for (index, message) in agent_messages().iter().enumerate() {
        seeds.push((format!("agent_message_{index}"), with_selector(1, body(message))));
    }
    let heartbeat = StationDatagram::Heartbeat {
        sequence: 7,
        station_time_ns: 123_456_789,
    };
    let correction = StationDatagram::Correction {
        sequence: 8,
        correction: HipCorrection {
            left_roll: 0.01,
            left_pitch: -0.02,
            right_roll: 0.03,
            right_pitch: -0.04,
        },
        valid_for_ms: 150,
    };
    seeds.push(("station_heartbeat".into(), with_selector(2, body(&heartbeat))));
    seeds.push(("station_correction".into(), with_selector(2, body(&correction))));
    let walk_request = StationDatagram::WalkVelocity {
        sequence: 9,
        velocity: protocol::WalkVelocity {
            forward: 0.1,
            left: -0.02,
            turn: 0.3,
        },
        valid_for_ms: 100,
    };
    seeds.push((
        "station_walk_velocity".into(),
        with_selector(2, body(&walk_request)),
    ));
    let placement = StationDatagram::FootPlacement {
        sequence: 10,
        placement: protocol::FootPlacement {
            forward: 0.02,
            left: -0.01,
        },
        valid_for_ms: 100,
    };
    seeds.push((
        "station_foot_placement".into(),
        with_selector(2, body(&placement)),
    ));
    let frame = AgentDatagram::Sensors(SensorFrame::default());
    let echo = AgentDatagram::HeartbeatEcho {
        sequence: 7,
        station_time_ns: 123_456_789,
        robot_time_ns: 987_654_321,
    };
    seeds.push(("agent_sensors".into(), with_selector(3, body(&frame))));
    seeds.push(("agent_echo".into(), with_selector(3, body(&echo))));
    seeds
}

fn wire_stream_seeds() -> Seeds {
    let mut station = Vec::new();
    for message in station_messages() {
        encode_frame(&message, &mut station).expect("frame");
    }
    let mut agent = Vec::new();
    for message in agent_messages() {
        encode_frame(&message, &mut agent).expect("frame");
    }
    vec![
        ("station_stream".into(), with_selector(0x07, station)),
        ("agent_stream".into(), with_selector(0x80 | 0x03, agent)),
    ]
}

fn calibration_seeds() -> Seeds {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../calibration/data");
    let mut seeds = Vec::new();
    for (selector, name) in [(0u8, "gaits.json"), (2u8, "policy_hand_tuned.json")] {
        let bytes = std::fs::read(data.join(name)).expect("shipped calibration file");
        // Whole file (selector high bit set), and its content alone for the enveloped mode.
        seeds.push((
            format!("whole_{name}"),
            with_selector(0x80 | selector, bytes.clone()),
        ));
        let value: serde_json::Value = serde_json::from_slice(&bytes).expect("json");
        let content = serde_json::to_vec(&value["content"]).expect("content");
        seeds.push((format!("content_{name}"), with_selector(selector, content)));
    }
    for selector in [1u8, 3, 4, 5] {
        seeds.push((
            format!("empty_content_{selector}"),
            with_selector(selector, b"{}".to_vec()),
        ));
    }
    seeds
}

fn mcap_seeds() -> Seeds {
    let directory = std::env::temp_dir().join(format!("nao-fuzz-seed-{}", std::process::id()));
    std::fs::create_dir_all(&directory).expect("scratch");
    let path = directory.join("seed.mcap");
    let _ = std::fs::remove_file(&path);
    let session = SessionInfo::new("fuzz-seed", "stand-in");
    let recorder =
        Recorder::create(&path, &session, RecorderOptions::default(), VirtualClock::new()).expect("recorder");
    let topic = Topic::<StationDatagram>::new("/station/heartbeat");
    for sequence in 0..20 {
        recorder.try_record(
            &topic,
            &StationDatagram::Heartbeat {
                sequence,
                station_time_ns: sequence * 100_000_000,
            },
        );
    }
    recorder.finish().expect("finish");
    let finished = std::fs::read(&path).expect("seed file");
    let torn = finished[..finished.len() * 2 / 3].to_vec();
    let _ = std::fs::remove_dir_all(&directory);
    vec![("finished.mcap".into(), finished), ("torn.mcap".into(), torn)]
}

fn all_seeds() -> Vec<(&'static str, Seeds)> {
    vec![
        ("wire_decode", wire_decode_seeds()),
        ("wire_stream", wire_stream_seeds()),
        ("calibration_file", calibration_seeds()),
        ("mcap_read", mcap_seeds()),
    ]
}

fn files_in(target: &str) -> Seeds {
    let mut files: Vec<_> = std::fs::read_dir(corpus_directory(target))
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .map(|entry| {
                    let name = entry.file_name().to_string_lossy().into_owned();
                    (name, std::fs::read(entry.path()).expect("corpus file"))
                })
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

fn decode_wire_seed(bytes: &[u8]) -> bool {
    let Some((&selector, rest)) = bytes.split_first() else {
        return false;
    };
    let mut framed = vec![wire::WIRE_VERSION];
    framed.extend_from_slice(rest);
    match selector & 0x03 {
        0 => wire::decode::<StationMessage>(&framed).is_ok(),
        1 => wire::decode::<AgentMessage>(&framed).is_ok(),
        2 => wire::decode::<StationDatagram>(&framed).is_ok(),
        _ => wire::decode::<AgentDatagram>(&framed).is_ok(),
    }
}

#[test]
fn seed_corpus_is_valid() {
    if std::env::var_os("WRITE_FUZZ_CORPUS").is_some() {
        for (target, seeds) in all_seeds() {
            let directory = corpus_directory(target);
            std::fs::create_dir_all(&directory).expect("corpus directory");
            for (name, bytes) in seeds {
                std::fs::write(directory.join(name), bytes).expect("corpus file");
            }
        }
    }
    let wire_files = files_in("wire_decode");
    assert!(
        wire_files.len() >= 10,
        "run with WRITE_FUZZ_CORPUS=1 to create the corpus"
    );
    for (name, bytes) in &wire_files {
        assert!(decode_wire_seed(bytes), "wire seed {name} does not decode");
    }
    let stream_files = files_in("wire_stream");
    assert_eq!(stream_files.len(), 2);
    for (name, bytes) in &stream_files {
        let decoded = if bytes[0] & 0x80 == 0 {
            let mut decoder = wire::FrameDecoder::<StationMessage>::new();
            decoder.push(&bytes[1..]);
            std::iter::from_fn(|| decoder.next_message().ok().flatten()).count()
        } else {
            let mut decoder = wire::FrameDecoder::<AgentMessage>::new();
            decoder.push(&bytes[1..]);
            std::iter::from_fn(|| decoder.next_message().ok().flatten()).count()
        };
        assert!(decoded >= 3, "stream seed {name} holds {decoded} messages");
    }
    let calibration_files = files_in("calibration_file");
    let whole = |name: &str| {
        calibration_files
            .iter()
            .find(|(file_name, _)| file_name == name)
            .map(|(_, bytes)| bytes[1..].to_vec())
            .expect("seed present")
    };
    let path = Path::new("seed.json");
    file::parse::<GaitDatabase>(path, &whole("whole_gaits.json")).expect("gait seed parses");
    file::parse::<HandTunedPolicy>(path, &whole("whole_policy_hand_tuned.json")).expect("policy seed parses");
    let mcap_files = files_in("mcap_read");
    assert_eq!(mcap_files.len(), 2);
    let total: usize = all_corpus_bytes();
    assert!(
        total < 32 * 1024,
        "the seed corpora should stay small: {total} bytes"
    );
}

fn all_corpus_bytes() -> usize {
    ["wire_decode", "wire_stream", "calibration_file", "mcap_read"]
        .iter()
        .flat_map(|target| files_in(target))
        .map(|(_, bytes)| bytes.len())
        .sum()
}

#[test]
fn damaged_mcap_seeds_are_read_without_panicking() {
    let directory = std::env::temp_dir().join(format!("nao-fuzz-replay-{}", std::process::id()));
    std::fs::create_dir_all(&directory).expect("scratch");
    for (name, bytes) in files_in("mcap_read") {
        // Every prefix length class and a flipped byte in each region, as the fuzzer would start.
        for cut in [
            0,
            1,
            8,
            bytes.len() / 3,
            bytes.len() / 2,
            bytes.len().saturating_sub(1),
        ] {
            let input = directory.join("input.mcap");
            let mut damaged = bytes[..cut.min(bytes.len())].to_vec();
            if let Some(byte) = damaged.get_mut(cut / 2) {
                *byte ^= 0x40;
            }
            std::fs::write(&input, &damaged).expect("write");
            let _ = logs::info(&input);
            let _ = logs::check(&input);
            let recovered = directory.join("recovered.mcap");
            let _ = std::fs::remove_file(&recovered);
            if logs::recover(&input, &recovered).is_ok() {
                assert!(
                    logs::info(&recovered).is_ok(),
                    "{name} cut at {cut}: recovered file unreadable"
                );
            }
        }
    }
    let _ = std::fs::remove_dir_all(&directory);
}

/// Set in the child process that replays one regression input.
const CHILD_VARIABLE: &str = "FUZZ_REGRESSION_CHILD";

fn regression_input(target: &str, name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../fuzz/regressions")
        .join(target)
        .join(name)
}

/// The calls of the `mcap_read` fuzz target, on one file.
fn read_damaged_mcap(input: &Path) {
    let scratch = std::env::temp_dir().join(format!("nao-fuzz-regression-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).expect("scratch");
    let copy = scratch.join("input.mcap");
    std::fs::copy(input, &copy).expect("copy");
    let _ = logs::info(&copy);
    let _ = logs::check(&copy);
    if let Ok(mut index) = logs::LogIndex::open(&copy) {
        for message in index.replay().take(10_000) {
            let _ = message;
        }
    }
    let recovered = scratch.join("recovered.mcap");
    if logs::recover(&copy, &recovered).is_ok() {
        assert!(logs::info(&recovered).is_ok(), "recovered file unreadable");
    }
    let _ = std::fs::remove_dir_all(&scratch);
}

/// Replays the regression inputs in a child process whose address space is capped at 2 GiB (`ulimit -v`),
/// so an input that makes the reader ask for gigabytes aborts the child and fails the test, instead of
/// passing on a machine with memory to spare.
fn replay_in_child(test_name: &str) -> std::process::Output {
    let executable = std::env::current_exe().expect("test executable");
    std::process::Command::new("sh")
        .arg("-c")
        .arg("ulimit -v 2097152 && exec \"$0\" \"$1\" --exact --ignored --nocapture")
        .arg(executable)
        .arg(test_name)
        .env(CHILD_VARIABLE, "1")
        .output()
        .expect("child runs")
}

#[test]
#[ignore = "run as a child process by the regression test below"]
fn child_reads_every_damaged_mcap_regression() {
    if std::env::var_os(CHILD_VARIABLE).is_none() {
        return;
    }
    let directory = regression_input("mcap_read", "");
    let mut inputs: Vec<PathBuf> = std::fs::read_dir(&directory)
        .expect("fuzz/regressions/mcap_read")
        .map(|entry| entry.expect("entry").path())
        .collect();
    inputs.sort();
    for input in inputs {
        eprintln!("reading {}", input.display());
        read_damaged_mcap(&input);
    }
}

/// Every input the `mcap_read` fuzz target has found, each kept under fuzz/regressions/mcap_read/:
/// - `huge_chunk_allocation`: a chunk header whose uncompressed size is about 2^62 bytes, which mcap 0.26's
///   linear reader passed to `reserve_exact`;
/// - `metadata_name_length`: a metadata record whose name claims 3.4 GB inside a small record (binrw reserves
///   a string's declared length before reading it);
/// - `record_length_oom`: a record length of a few GB;
/// - `footer_length_schema_name`: a footer whose length says 21 instead of 20 and a summary schema whose name
///   claims 2.5 GB: mcap's summary reader ignores the footer's length, the guard skipped the summary for it.
///
/// Each once aborted the process on a failed allocation. A station that opens a damaged log must get an
/// error instead; `logs/src/reader/guard.rs` checks every length prefix first.
#[test]
fn damaged_lengths_do_not_abort_the_reader() {
    let output = replay_in_child("child_reads_every_damaged_mcap_regression");
    assert!(
        output.status.success(),
        "reading fuzz/regressions/mcap_read/ ended with {:?}: {}",
        output.status,
        String::from_utf8_lossy(&output.stderr)
            .lines()
            .rev()
            .take(8)
            .collect::<Vec<_>>()
            .join("\n")
    );
}
