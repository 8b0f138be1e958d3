//! Revocation: `agent --revoke FINGERPRINT`, run while the station is connected to a running `agent`
//! process, makes that agent close the station's connection (it polls the trust file's metadata once a
//! second), refuse its reconnections, and keep the trust file's comments. Editing the file by hand and
//! sending SIGHUP does the same without waiting for the poll. Before, a removed fingerprint kept its
//! connection, and could reconnect, until the agent restarted.

mod link_support;

use std::process::Command;
use std::time::{Duration, Instant};

use link::{ControlState, Role, TrustStore};
use link_support::{AgentProcess, connect, paired, spawn_agent, wait_until};

/// A drop must come from the revocation, not from the link's own loss detection (3 s idle timeout);
/// the poll interval is 1 s.
const DROP_BOUND: Duration = Duration::from_millis(2500);

fn agent_tool(arguments: &[&str]) {
    let output = Command::new(tests::binary("agent").expect("agent binary"))
        .args(arguments)
        .output()
        .expect("agent runs");
    assert!(
        output.status.success(),
        "agent {arguments:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// Every log line the agent has written so far.
fn drain(agent: &AgentProcess, into: &mut Vec<String>) {
    while let Ok(line) = agent.log.try_recv() {
        into.push(line);
    }
}

#[test]
fn a_revoked_station_is_dropped_and_refused_and_comments_survive() {
    let pairing = paired("revoke");
    let directory = pairing.agent_directory.clone();
    let trust_file = TrustStore::path(&directory, Role::Station);
    let station = pairing.station.fingerprint().to_string();
    let other = "ef".repeat(32);
    // The operator's own notes, which every edit must keep.
    let written =
        format!("# lab stations (ask Ana before adding one)\n\n{station}  # bench PC\n{other} spare\n");
    std::fs::write(&trust_file, &written).expect("writes");
    let agent = spawn_agent(&["--body", "stand-in"], &directory);
    let config = directory.to_str().expect("utf-8 path");
    let mut log = Vec::new();

    // Revoked with the command, picked up by the running agent's poll.
    let link = connect(agent.address, &pairing.station, pairing.agent, false);
    assert_eq!(
        link.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    agent_tool(&["--revoke", &station, "--config-dir", config]);
    let revoked = Instant::now();
    assert!(
        wait_until(Duration::from_secs(5), || !link.statistics().connected),
        "the revoked station stayed connected"
    );
    let by_poll = revoked.elapsed();
    assert_eq!(
        std::fs::read_to_string(&trust_file).expect("reads"),
        format!("# lab stations (ask Ana before adding one)\n\n{other} spare\n"),
        "the comments did not survive the revocation"
    );
    // It keeps trying (the client may count a QUIC connection before the agent checks its certificate),
    // and never gets a handshake answered again.
    assert!(
        !wait_until(Duration::from_secs(2), || link.control() == ControlState::Allowed),
        "the revoked station was admitted again"
    );
    let fresh = connect(agent.address, &pairing.station, pairing.agent, false);
    assert_eq!(
        fresh.wait_for_handshake(Duration::from_secs(2)),
        ControlState::NotConnected,
        "a new connection of the revoked station was admitted"
    );
    drop(fresh);
    drop(link);
    drain(&agent, &mut log);
    let revocation_line = log
        .iter()
        .find(|line| line.contains("revoked"))
        .cloned()
        .unwrap_or_else(|| panic!("the agent did not log the revocation: {log:#?}"));
    assert!(
        log.iter().any(|line| line.contains("refused a connection")),
        "the reconnection was not refused: {log:#?}"
    );

    // Trusted again with the command, revoked by hand and SIGHUP.
    agent_tool(&["--trust", &station, "--config-dir", config]);
    let deadline = Instant::now() + Duration::from_secs(5);
    let mut trusted_again = false;
    while !trusted_again && Instant::now() < deadline {
        if let Ok(line) = agent.log.recv_timeout(Duration::from_millis(100)) {
            trusted_again = line.contains("now trusted");
        }
    }
    assert!(trusted_again, "the running agent did not pick up `agent --trust`");
    let link = connect(agent.address, &pairing.station, pairing.agent, false);
    assert_eq!(
        link.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed,
        "trusting again did not take effect"
    );
    let text = std::fs::read_to_string(&trust_file).expect("reads");
    let edited: String = text
        .lines()
        .filter(|line| !line.starts_with(&station))
        .map(|line| format!("{line}\n"))
        .collect();
    std::fs::write(&trust_file, edited).expect("writes");
    let hangup = Command::new("kill")
        .args(["-HUP", &agent.child.id().to_string()])
        .status()
        .expect("kill runs");
    assert!(hangup.success());
    let signalled = Instant::now();
    assert!(
        wait_until(Duration::from_secs(5), || !link.statistics().connected),
        "SIGHUP did not drop the revoked station"
    );
    let by_signal = signalled.elapsed();
    println!(
        "REVOKE: connection dropped {:.0} ms after `agent --revoke` (1 s poll), {:.0} ms after SIGHUP; \
         agent log: {revocation_line}",
        by_poll.as_secs_f64() * 1e3,
        by_signal.as_secs_f64() * 1e3
    );
    assert!(by_poll <= DROP_BOUND, "dropped only after {by_poll:?}");
    assert!(by_signal <= DROP_BOUND, "dropped only after {by_signal:?}");
    drop(link);
    drop(agent);
    let _ = std::fs::remove_dir_all(&directory);
}
