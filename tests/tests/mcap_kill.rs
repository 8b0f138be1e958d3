//! Real process kills: a child process records at a steady rate (200 Hz counter, 83 Hz sensor frames) on a
//! live monotonic clock and is killed with SIGKILL at several points, three fixed and two random. Each file must then be found and
//! recovered by the start-up pass on its own, lose at most about a second, and have no hole inside.
//!
//! The child is this same test executable, re-run on the ignored test `child_records_until_killed` with
//! `MCAP_KILL_CHILD_DIR` set, so no extra binary has to be built.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

use logs::{LogIndex, MessageTime, MonotonicClock, Recorder, RecorderOptions, SessionInfo, Topic};
use protocol::SensorFrame;

const CHILD_DIR: &str = "MCAP_KILL_CHILD_DIR";

/// Runs only as the child: records until killed.
#[test]
#[ignore = "the child side of mcap_kill; it records until killed"]
fn child_records_until_killed() {
    let Ok(directory) = std::env::var(CHILD_DIR) else {
        return;
    };
    let session = SessionInfo::new("kill-test", "sim");
    let path = Path::new(&directory).join(logs::session_file_name(&session, SystemTime::now()));
    let recorder =
        Recorder::create(&path, &session, RecorderOptions::default(), MonotonicClock::new()).expect("create");
    let counter = Topic::<u64>::new("/count");
    let sensors = Topic::<SensorFrame>::new("/robot/sensors");
    println!("recording {}", path.display());
    let start = Instant::now();
    let mut sequence = 0_u64;
    let mut frames = 0_u64;
    loop {
        let now = recorder.now_unix_ns();
        recorder.try_record_at(&counter, &sequence, MessageTime::sample(now, now, sequence));
        // 83 Hz frames interleaved with the 200 Hz counter.
        if sequence * 83 / 200 >= frames {
            let frame = SensorFrame {
                sequence: frames,
                robot_time_ns: frames * 12_000_000,
                ..SensorFrame::default()
            };
            recorder.try_record_at(&sensors, &frame, MessageTime::sample(now, now, frames));
            frames += 1;
        }
        sequence += 1;
        let next = start + Duration::from_millis(5) * u32::try_from(sequence).unwrap_or(u32::MAX);
        std::thread::sleep(next.saturating_duration_since(Instant::now()));
    }
}

fn unix_ns_now() -> u64 {
    u64::try_from(
        SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .expect("clock after 1970")
            .as_nanos(),
    )
    .expect("fits")
}

struct TempDir(PathBuf);

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Start the child, wait until it records, let it run for `run`, SIGKILL it; return when it started
/// recording and when it was killed.
fn record_and_kill(directory: &Path, run: Duration) -> (u64, u64) {
    let mut child = Command::new(std::env::current_exe().expect("current exe"))
        .args([
            "--exact",
            "child_records_until_killed",
            "--ignored",
            "--nocapture",
        ])
        .env(CHILD_DIR, directory)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .expect("spawn child");
    let stdout = child.stdout.take().expect("child stdout");
    let mut lines = BufReader::new(stdout).lines();
    let started = lines
        .by_ref()
        .map_while(Result::ok)
        .any(|line| line.starts_with("recording "));
    assert!(started, "child never started recording");
    let started_at = unix_ns_now();
    std::thread::sleep(run);
    let killed_at = unix_ns_now();
    child.kill().expect("SIGKILL"); // Child::kill is SIGKILL on Unix
    child.wait().expect("reap child");
    (started_at, killed_at)
}

/// Two kill times between 0.2 and 4 s from `seed` (SplitMix64: no dependency for two numbers).
fn random_kill_points(seed: u64) -> [u64; 2] {
    let mut state = seed;
    let mut next = || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut mixed = state;
        mixed = (mixed ^ (mixed >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        mixed = (mixed ^ (mixed >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        200 + (mixed ^ (mixed >> 31)) % 3_800
    };
    [next(), next()]
}

#[test]
fn kill_minus_nine_loses_at_most_about_a_second_and_start_up_recovers_it() {
    let root = TempDir(std::env::temp_dir().join(format!("mcap-kill-{}", std::process::id())));
    let _ = std::fs::remove_dir_all(&root.0);
    // Three fixed points (before the first fsync, between flushes, after a few fsyncs) and two random
    // ones, from a seed printed here and taken from MCAP_KILL_SEED when set, so a failure can be re-run.
    let seed = std::env::var("MCAP_KILL_SEED")
        .ok()
        .and_then(|seed| seed.parse::<u64>().ok())
        .unwrap_or_else(|| unix_ns_now() % 1_000_000);
    let random_points = random_kill_points(seed);
    eprintln!("kill points: fixed 350, 1300, 3700 ms; random {random_points:?} ms (MCAP_KILL_SEED={seed})");
    let points = [350_u64, 1_300, 3_700].into_iter().chain(random_points);
    for (round, run_ms) in points.enumerate() {
        let directory = root.0.join(format!("round{round}"));
        std::fs::create_dir_all(&directory).expect("dir");
        let (started_at, killed_at) = record_and_kill(&directory, Duration::from_millis(run_ms));

        let outcome = logs::recover_unfinished_in(&directory).expect("start-up recovery");
        assert_eq!(outcome.recovered.len(), 1, "round {round}: {outcome:?}");
        assert!(
            outcome.in_use.is_empty() && outcome.failed.is_empty(),
            "{outcome:?}"
        );
        let report = &outcome.recovered[0];
        // Killed before the first flush, nothing may be left; what counts is how much time is missing.
        let kept_until = report.last_message_unix_ns.max(started_at);
        let lost_seconds = killed_at.saturating_sub(kept_until) as f64 / 1e9;
        eprintln!("round {round}: killed after {run_ms} ms, {lost_seconds:.3} s lost; {report}");
        assert!(
            lost_seconds <= 1.1,
            "round {round} (killed after {run_ms} ms): lost {lost_seconds:.3} s: {report}"
        );
        assert!(logs::is_finished(&report.output));
        assert!(logs::check(&report.output).expect("check").is_ok());

        // The counter has no hole: only the tail is lost.
        let mut index = LogIndex::open(&report.output).expect("open recovered");
        let end = index.end_unix_ns() + 1;
        let counts: Vec<u64> = index
            .topic_between("/count", 0, end)
            .unwrap_or_default()
            .iter()
            .map(|message| message.decode::<u64>().expect("decode"))
            .collect();
        assert_eq!(
            counts,
            (0..counts.len() as u64).collect::<Vec<_>>(),
            "round {round}"
        );
        // 200 Hz for the run, less at most 1.1 s of loss.
        let expected = (run_ms as f64 / 5.0) as usize;
        assert!(
            counts.len() + 220 >= expected,
            "round {round}: {} counter messages after {run_ms} ms",
            counts.len()
        );
        // Recovered once: the next start-up has nothing to do.
        let again = logs::recover_unfinished_in(&directory).expect("again");
        assert!(again.recovered.is_empty());
    }
}
