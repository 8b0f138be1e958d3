//! The log tools as a user runs them: the built `station` binary on a real lockstep log (a 4 s walk with
//! its configuration, sensors, inputs and outputs), on copies of it and on files that are not MCAP.
//!
//! - No tool destroys a file: `cut`, `recover` and `export -o` refuse an existing output without
//!   `--force` and an output that is their input (by another spelling, or a hard link) even with it,
//!   with exit status 2, the file untouched and no temporary file left behind.
//! - Random bytes, an empty file and a text file are "PATH: not an MCAP file" with exit status 1 for
//!   every subcommand.
//! - Cut and recovered files start their timeline at their first message (checked by Python's `mcap`,
//!   `tests/python/check_timeline.py`), carry their own counts in their metadata, and a cut replays.
//! - CSV column names are unique; `logs replay --speed` is gone.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::Duration;

use station::lockstep::walk::{NoCorrection, WalkPlan, run_walk};
use station::lockstep::{LockstepConfig, LockstepRecorder};
use station::setup::{WalkChoice, station_config};

struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn temp_dir(name: &str) -> TempDir {
    let path = std::env::temp_dir().join(format!("logs-tools-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&path);
    std::fs::create_dir_all(&path).expect("temp dir");
    TempDir(path)
}

/// A finished lockstep log of a 4 s walk, as `station run --lockstep` records it.
fn record_walk(path: &Path) {
    let station = station_config(&WalkChoice::Gait).expect("station config");
    let config = LockstepConfig {
        sim: sim::SimConfig {
            seed: 5,
            ..sim::SimConfig::default()
        },
        executor: Default::default(),
        station,
    };
    let session = logs::SessionInfo::new("lockstep", "sim").with_seed(5);
    let recorder = LockstepRecorder::create(path, &session, &config.station).expect("recorder");
    run_walk(
        config,
        &WalkPlan::for_duration(Duration::from_secs(4)),
        Some(recorder),
        &mut NoCorrection,
    )
    .expect("walk");
}

/// Run `station ARGS` in `directory` (so relative paths are a user's).
fn station(directory: &Path, args: &[&str]) -> Output {
    Command::new(tests::binary("station").expect("station binary"))
        .current_dir(directory)
        .args(args)
        .output()
        .expect("run station")
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

/// Names in `directory`, sorted.
fn listing(directory: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(directory)
        .expect("list")
        .map(|entry| entry.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn python_timeline_check(files: &[&Path]) -> (bool, String) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("python/check_timeline.py");
    let output = Command::new("python3")
        .arg(&script)
        .args(files)
        .output()
        .expect("python3 must be installed (./x test installs ci/requirements.txt)");
    (
        output.status.success(),
        format!("{}{}", stdout(&output), stderr(&output)),
    )
}

#[test]
fn writing_tools_refuse_existing_outputs_and_their_own_input() {
    let directory = temp_dir("refuse");
    let log = directory.0.join("walk.mcap");
    record_walk(&log);
    let original = std::fs::read(&log).expect("read log");
    let other = directory.0.join("other.mcap");
    std::fs::write(&other, b"a file the user keeps").expect("write other");
    std::fs::hard_link(&log, directory.0.join("link.mcap")).expect("hard link");

    // The input by another spelling or a hard link: refused even with --force.
    for (output, force) in [("./walk.mcap", false), ("walk.mcap", true), ("link.mcap", true)] {
        let mut args = vec![
            "logs",
            "cut",
            "walk.mcap",
            "--from",
            "1",
            "--to",
            "2",
            "-o",
            output,
        ];
        if force {
            args.push("--force");
        }
        let result = station(&directory.0, &args);
        assert_eq!(
            result.status.code(),
            Some(2),
            "cut -o {output}: {}",
            stderr(&result)
        );
        assert!(stderr(&result).contains("is the input"), "{}", stderr(&result));
        let result = station(
            &directory.0,
            &["logs", "recover", "walk.mcap", "-o", output, "--force"],
        );
        assert_eq!(
            result.status.code(),
            Some(2),
            "recover -o {output}: {}",
            stderr(&result)
        );
    }
    // An existing output: refused without --force, named, with what to do.
    for args in [
        vec![
            "logs",
            "cut",
            "walk.mcap",
            "--from",
            "1",
            "--to",
            "2",
            "-o",
            "other.mcap",
        ],
        vec!["logs", "recover", "walk.mcap", "-o", "other.mcap"],
        vec![
            "logs",
            "export",
            "walk.mcap",
            "--topic",
            "/robot/sensors",
            "-o",
            "other.mcap",
        ],
    ] {
        let result = station(&directory.0, &args);
        assert_eq!(result.status.code(), Some(2), "{args:?}: {}", stderr(&result));
        assert!(
            stderr(&result).contains("other.mcap exists; pass --force to overwrite"),
            "{args:?}: {}",
            stderr(&result)
        );
    }
    assert_eq!(
        std::fs::read(&other).expect("read other"),
        b"a file the user keeps"
    );
    assert_eq!(
        std::fs::read(&log).expect("read log"),
        original,
        "the input changed"
    );

    // With --force the output is replaced, through a temporary file that does not stay behind.
    let result = station(
        &directory.0,
        &[
            "logs",
            "cut",
            "walk.mcap",
            "--from",
            "1",
            "--to",
            "2",
            "-o",
            "other.mcap",
            "--force",
        ],
    );
    assert!(result.status.success(), "{}", stderr(&result));
    assert!(logs::is_finished(&other));
    assert_eq!(listing(&directory.0), ["link.mcap", "other.mcap", "walk.mcap"]);
    assert_eq!(
        std::fs::read(&log).expect("read log"),
        original,
        "the input changed"
    );
}

#[test]
fn files_that_are_not_mcap_are_named_and_fail_every_subcommand() {
    let directory = temp_dir("not-mcap");
    // Fixed pseudo-random bytes (a 64-bit LCG), so a failure reproduces.
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let random: Vec<u8> = (0..100)
        .map(|_| {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
            (state >> 56) as u8
        })
        .collect();
    std::fs::write(directory.0.join("random.mcap"), random).expect("write");
    std::fs::write(directory.0.join("empty.mcap"), b"").expect("write");
    std::fs::write(directory.0.join("text.mcap"), b"topic,value\n/a,1\n").expect("write");
    for name in ["random.mcap", "empty.mcap", "text.mcap"] {
        let subcommands: [Vec<&str>; 6] = [
            vec!["info", name],
            vec!["check", name],
            vec!["recover", name, "-o", "out.mcap"],
            vec!["cut", name, "--from", "0", "--to", "1", "-o", "out.mcap"],
            vec!["export", name, "--topic", "/robot/sensors"],
            vec!["replay", name],
        ];
        for subcommand in subcommands {
            let mut args = vec!["logs"];
            args.extend(&subcommand);
            let result = station(&directory.0, &args);
            assert_eq!(result.status.code(), Some(1), "{args:?}: {}", stderr(&result));
            assert!(
                stderr(&result).contains(&format!("{name}: not an MCAP file")),
                "{args:?}: {}",
                stderr(&result)
            );
            assert!(!stdout(&result).contains("NEEDS RECOVERY"), "{args:?}");
        }
    }
    assert_eq!(listing(&directory.0), ["empty.mcap", "random.mcap", "text.mcap"]);
}

#[test]
fn cut_and_recovered_files_start_at_their_first_message_count_themselves_and_replay() {
    let directory = temp_dir("timeline");
    let log = directory.0.join("walk.mcap");
    record_walk(&log);
    let source = logs::info(&log).expect("info");

    let result = station(
        &directory.0,
        &[
            "logs",
            "cut",
            "walk.mcap",
            "--from",
            "1.5",
            "--to",
            "3",
            "-o",
            "cut.mcap",
        ],
    );
    assert!(result.status.success(), "{}", stderr(&result));
    // A crash: the first 60 % of the file, recovered.
    let bytes = std::fs::read(&log).expect("read");
    std::fs::write(directory.0.join("crashed.mcap"), &bytes[..bytes.len() * 6 / 10]).expect("write");
    let result = station(&directory.0, &["logs", "recover", "crashed.mcap"]);
    assert!(result.status.success(), "{}", stderr(&result));
    let result = station(
        &directory.0,
        &["logs", "recover", "walk.mcap", "-o", "rewritten.mcap"],
    );
    assert!(result.status.success(), "{}", stderr(&result));
    let cut = directory.0.join("cut.mcap");
    let recovered = directory.0.join("crashed.recovered.mcap");
    let rewritten = directory.0.join("rewritten.mcap");
    let (ok, text) = python_timeline_check(&[&cut, &recovered, &rewritten]);
    assert!(ok, "{text}");
    assert_eq!(text.matches("ok ").count(), 3, "{text}");

    // The cut's metadata counts the cut; the session's recorder counts are kept under another name.
    let info = logs::info(&cut).expect("info cut");
    let record = |name: &str| {
        info.metadata
            .iter()
            .find(|entry| entry.name == name)
            .map(|entry| &entry.values)
    };
    let cut_record = record("cut").expect("a cut record");
    assert_eq!(cut_record.get("messages"), Some(&info.messages.to_string()));
    assert_eq!(
        cut_record.get("source_messages"),
        Some(&source.messages.to_string())
    );
    assert!(record("recorder").is_none(), "{:?}", info.metadata);
    assert!(info.messages < source.messages);
    assert!(
        info.start_unix_ns >= source.start_unix_ns + 1_400_000_000,
        "{info:?}"
    );

    // The cut replays: the configuration came along, and every step in the window is recomputed.
    let result = station(&directory.0, &["logs", "replay", "cut.mcap"]);
    assert!(result.status.success(), "{}", stderr(&result));
    let steps_in_window = info
        .topics
        .iter()
        .find(|topic| topic.topic == "/station/inputs")
        .map(|topic| topic.messages)
        .expect("inputs in the cut");
    assert!(steps_in_window > 100, "{info:?}");
    assert!(
        stdout(&result).contains(&format!("{steps_in_window} steps recomputed")),
        "{}",
        stdout(&result)
    );
}

#[test]
fn csv_columns_are_unique_and_replay_has_no_speed() {
    let directory = temp_dir("csv");
    let log = directory.0.join("walk.mcap");
    record_walk(&log);
    let result = station(
        &directory.0,
        &[
            "logs",
            "export",
            "walk.mcap",
            "--topic",
            "/robot/sensors",
            "--format",
            "csv",
            "-o",
            "sensors.csv",
        ],
    );
    assert!(result.status.success(), "{}", stderr(&result));
    let csv = std::fs::read_to_string(directory.0.join("sensors.csv")).expect("csv");
    let header: Vec<&str> = csv.lines().next().expect("header").split(',').collect();
    let mut unique = header.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), header.len(), "duplicate columns in {header:?}");
    assert_eq!(header[..3], logs::CSV_RECORD_COLUMNS);
    assert!(
        header.contains(&"sequence"),
        "the frame's own sequence: {header:?}"
    );

    let result = station(&directory.0, &["logs", "replay", "walk.mcap", "--speed", "2"]);
    assert_eq!(result.status.code(), Some(2), "{}", stderr(&result));
}
