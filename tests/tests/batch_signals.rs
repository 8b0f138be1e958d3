//! SIGTERM and SIGINT of a batch tool (`station collect`) while it records: the process exits with
//! 128 + the signal number and the log it had open is finished, not left for recovery.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn first_log(directory: &Path) -> Option<PathBuf> {
    std::fs::read_dir(directory)
        .ok()?
        .filter_map(Result::ok)
        .map(|entry| entry.path())
        .find(|path| path.extension().is_some_and(|extension| extension == "mcap"))
}

fn signal_while_recording(signal: &str, expected_exit: i32) {
    let station = tests::binary("station").expect("station binary");
    let scratch = Scratch(std::env::temp_dir().join(format!("batch-signal-{signal}-{}", std::process::id())));
    let _ = std::fs::remove_dir_all(&scratch.0);
    let output = scratch.0.join("sets");
    let output_arg = output.to_string_lossy().into_owned();
    let child = Command::new(&station)
        .args([
            "collect",
            "--terrains",
            "flat",
            "--sets",
            "5",
            "--periods",
            "10",
            "--seed",
            "1",
        ])
        .args(["--out", &output_arg])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("start station collect");
    let deadline = Instant::now() + Duration::from_secs(30);
    let log = loop {
        if let Some(log) = first_log(&output) {
            break log;
        }
        assert!(Instant::now() < deadline, "no log appeared in 30 s");
        std::thread::sleep(Duration::from_millis(50));
    };
    // Let it record for a moment, so the file has chunks to lose.
    std::thread::sleep(Duration::from_millis(1_500));
    let sent = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(sent.success());
    let result = child.wait_with_output().expect("wait");
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(expected_exit), "{stderr}");
    assert!(stderr.contains("recording finished"), "{stderr}");
    assert!(
        logs::is_finished(&log),
        "{} was left unfinished: {stderr}",
        log.display()
    );
    let info = logs::info(&log).expect("info");
    assert!(info.finished && info.messages > 0, "{info:?}");
}

#[test]
fn sigterm_finishes_the_open_log_of_a_batch_tool() {
    signal_while_recording("TERM", 143);
}

#[test]
fn sigint_finishes_the_open_log_of_a_batch_tool() {
    signal_while_recording("INT", 130);
}
