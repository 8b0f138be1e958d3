//! `agent --status` and the summary line against the real binary: a running agent (stand-in body, one
//! station connected) rewrites its status file every second; `agent --status` prints its counters for a
//! person and exits 0; after SIGTERM the last status says stopped (`--status` exits 1) and the log ends
//! with one `summary:` line of the same counters.
#![allow(clippy::panic)] // Test plumbing fails the test loudly.

mod link_support;

use std::process::Command;
use std::time::Duration;

use agent::status::{self, Status};
use link::ControlState;
use link_support::{connect, paired, spawn_agent, wait_until};

fn status_command(agent: &std::path::Path, file: &std::path::Path) -> (Option<i32>, String) {
    let output = Command::new(agent)
        .arg("--status")
        .arg("--status-file")
        .arg(file)
        .output()
        .expect("agent --status runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    (output.status.code(), text)
}

#[test]
fn a_running_agent_shows_its_counters_and_says_when_it_stopped() {
    let pairing = paired("agent-status");
    let file = pairing.agent_directory.join("status");
    let binary = tests::binary("agent").expect("agent binary");

    // Nothing there yet: an error naming the file, exit 1.
    let (code, text) = status_command(&binary, &file);
    assert_eq!(code, Some(1), "{text}");
    assert!(
        text.contains("no status at") && text.contains(&file.display().to_string()),
        "{text}"
    );

    let mut agent = spawn_agent(
        &[
            "--body",
            "stand-in",
            "--status-file",
            file.to_str().expect("path"),
        ],
        &pairing.agent_directory,
    );
    let station = connect(agent.address, &pairing.station, pairing.agent, false);
    assert_eq!(
        station.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    // The file is rewritten every second: wait for one written after the station connected.
    let mut newest = None;
    assert!(
        wait_until(Duration::from_secs(5), || {
            newest = status::read(&file).ok();
            newest
                .as_ref()
                .is_some_and(|status| status.station_connections == 1 && status.frames_answered > 0)
        }),
        "no status with the station's connection in {}: {newest:?}",
        file.display()
    );
    let seen: Status = newest.expect("status");
    assert!(
        seen.running && seen.body == "stand-in" && seen.watchdog == "nominal",
        "{seen:?}"
    );
    assert_eq!(seen.pid, agent.child.id());
    // The memory lock's outcome, in words (locked as root or with LimitMEMLOCK=infinity).
    assert!(
        seen.memory.starts_with("memory locked") || seen.memory.starts_with("memory not locked"),
        "{seen:?}"
    );

    let (code, text) = status_command(&binary, &file);
    assert_eq!(code, Some(0), "{text}");
    for expected in [
        "on the stand-in body: running for",
        "frames answered",
        "1 connections, 0 refused (untrusted)",
        "watchdog nominal",
        "decode errors",
        "body thread",
    ] {
        assert!(text.contains(expected), "`{expected}` missing from:\n{text}");
    }

    drop(station);
    let signalled = Command::new("kill")
        .args(["-TERM", &agent.child.id().to_string()])
        .status()
        .expect("kill");
    assert!(signalled.success());
    assert!(
        wait_until(Duration::from_secs(6), || matches!(
            agent.child.try_wait(),
            Ok(Some(_))
        )),
        "the agent did not exit after SIGTERM"
    );
    // The log ends when the process's stderr closes.
    let mut log = Vec::new();
    while let Ok(line) = agent.log.recv_timeout(Duration::from_secs(2)) {
        log.push(line);
    }
    let summary = log
        .iter()
        .rev()
        .find(|line| line.starts_with("agent: summary: "))
        .unwrap_or_else(|| panic!("no summary line at exit:\n{}", log.join("\n")));
    let last = status::read(&file).expect("the last status");
    assert!(!last.running);
    assert!(
        summary.contains(&format!("{} frames answered", last.frames_answered))
            && summary.contains("station: 1 connections"),
        "{summary}"
    );
    let (code, text) = status_command(&binary, &file);
    assert_eq!(code, Some(1), "{text}");
    assert!(text.contains("stopped"), "{text}");
    let _ = std::fs::remove_dir_all(&pairing.agent_directory);
}
