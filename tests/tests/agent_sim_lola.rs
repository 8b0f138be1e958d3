//! The real `agent --body lola` against the simulator's LoLA server (`sim lola`), both as processes on a
//! Unix socket: the agent must answer the simulator's 896-byte frames with well-formed actuator messages,
//! unchanged from how it would talk to a NAO.
#![allow(clippy::unwrap_used, clippy::panic)] // Test plumbing fails the test loudly.

use std::process::{Command, Stdio};
use std::time::Duration;

fn statistic(text: &str, name: &str) -> u64 {
    let start = text
        .find(&format!("{name}: "))
        .unwrap_or_else(|| panic!("no {name} in {text}"))
        + name.len()
        + 2;
    text[start..]
        .chars()
        .take_while(char::is_ascii_digit)
        .collect::<String>()
        .parse()
        .unwrap()
}

#[test]
fn the_agent_answers_the_simulators_lola_server() {
    let directory = std::env::temp_dir().join(format!("agent-sim-lola-{}", std::process::id()));
    std::fs::create_dir_all(&directory).unwrap();
    let socket = directory.join("robocup");
    let simulator = Command::new(tests::binary("sim").unwrap())
        .args(["lola", "--socket", socket.to_str().unwrap(), "--duration", "4"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let mut agent = Command::new(tests::binary("agent").unwrap())
        .args([
            "--body",
            "lola",
            "--lola-socket",
            socket.to_str().unwrap(),
            "--listen",
            "127.0.0.1:0",
        ])
        .args(["--config-dir", directory.join("config").to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let output = simulator.wait_with_output().unwrap();
    agent.kill().unwrap();
    agent.wait().unwrap();
    let report = format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(output.status.success(), "{report}");
    // The agent may reconnect once if a loaded machine stalls it past LoLA's patience; it must connect.
    assert!(statistic(&report, "clients") >= 1, "{report}");
    assert_eq!(statistic(&report, "messages_malformed"), 0, "{report}");
    let sent = statistic(&report, "frames_sent");
    let answered = statistic(&report, "messages_received");
    // This checks the conversation, not real-time performance: a debug-build simulator on a loaded
    // machine serves fewer than 83 frames a second and the agent may drain or reconnect (seen: 74 answers
    // to 142 frames at load average 8 before the agent's body thread ran SCHED_FIFO; 306 of 307 with it,
    // at load average 4). The answered share is printed.
    println!("the agent answered {answered} of {sent} frames");
    assert!(sent >= 50 && answered >= 40, "{report}");
    std::fs::remove_dir_all(directory).unwrap();
}
