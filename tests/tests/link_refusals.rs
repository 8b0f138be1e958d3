//! Refused peers, played by an independent QUIC and TLS client (aioquic, `tests/python/quic_refusals.py`)
//! against a real `agent` process: a fresh certificate, no certificate and a wrong ALPN are refused
//! during the handshake, each logged by the agent; a paired key (made by Python, trusted with
//! `agent --trust`) speaking an old protocol version gets the agent's `Hello` back and its command is
//! refused with `VersionMismatch`; a second paired key, while the project's station controls the robot, is
//! told it is read-only and its commands are refused naming the holder. Each case's time and the agent's
//! log line are printed.

mod link_support;

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use link_support::{AgentProcess, paired, scratch_directory, spawn_agent};
use protocol::wire::{FrameDecoder, encode_frame};
use protocol::{
    AgentMessage, CommandEnvelope, Hello, NackReason, PROTOCOL_VERSION, Reply, StationMessage, schema_hash,
};

const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/python/quic_refusals.py");

/// What one case printed.
struct Outcome {
    connected: bool,
    milliseconds: f64,
    error_code: Option<u64>,
    reason: String,
    received: Vec<u8>,
}

fn python(arguments: &[&str]) -> String {
    let output = Command::new("python3")
        .arg(SCRIPT)
        .args(arguments)
        .output()
        .expect("python3 runs (pip install -r ci/requirements.txt)");
    assert!(
        output.status.success(),
        "quic_refusals.py {arguments:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout).trim().to_owned()
}

fn play(agent: &AgentProcess, case: &str, extra: &[&str]) -> Outcome {
    let host = agent.address.ip().to_string();
    let port = agent.address.port().to_string();
    let mut arguments = vec![host.as_str(), port.as_str(), case];
    arguments.extend_from_slice(extra);
    let line = python(&arguments);
    let json: serde_json::Value = serde_json::from_str(&line).expect("quic_refusals.py prints one JSON line");
    let received = json["received"].as_str().unwrap_or_default();
    Outcome {
        connected: json["connected"].as_bool().unwrap_or(false),
        milliseconds: json["ms"].as_f64().unwrap_or(f64::NAN),
        error_code: json["error_code"].as_u64(),
        reason: json["reason"].as_str().unwrap_or_default().to_owned(),
        received: (0..received.len() / 2)
            .filter_map(|index| u8::from_str_radix(&received[2 * index..2 * index + 2], 16).ok())
            .collect(),
    }
}

/// The agent's log lines that arrive within a short while (the agent logs as it refuses).
fn agent_said(agent: &AgentProcess) -> Vec<String> {
    let mut lines = Vec::new();
    while let Ok(line) = agent.log.recv_timeout(Duration::from_millis(300)) {
        lines.push(line);
    }
    lines
}

/// Every agent message in what the agent sent on the command stream.
fn agent_messages(received: &[u8]) -> Vec<AgentMessage> {
    let mut decoder = FrameDecoder::<AgentMessage>::new();
    decoder.push(received);
    std::iter::from_fn(|| decoder.next_message().ok().flatten()).collect()
}

fn trust(directory: &Path, fingerprint: &str) {
    let output = Command::new(tests::binary("agent").expect("agent binary"))
        .args(["--trust", fingerprint, "--config-dir"])
        .arg(directory)
        .output()
        .expect("agent runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

/// The old-protocol station's stream: its `Hello` with the previous version, then a command.
fn old_station_frames() -> Vec<u8> {
    let mut frames = Vec::new();
    let hello = Hello {
        protocol_version: PROTOCOL_VERSION - 1,
        schema_hash: schema_hash(),
        software: "station 0.0.1 (aioquic)".into(),
    };
    encode_frame(&StationMessage::Hello(hello), &mut frames).expect("encodes");
    let command = CommandEnvelope {
        id: 1,
        command: protocol::Command::Arm,
        expires_at_robot_ns: CommandEnvelope::NEVER_EXPIRES,
    };
    encode_frame(&StationMessage::Command(command), &mut frames).expect("encodes");
    frames
}

#[test]
fn an_independent_client_is_refused_in_each_way_and_the_agent_says_why() {
    let pairing = paired("refusals");
    let identities = scratch_directory("refusal-identities");
    let paired_identity = identities.join("paired");
    let fresh_identity = identities.join("fresh");
    let paired_fingerprint = python(&["--make-identity", paired_identity.to_str().expect("utf-8")]);
    python(&["--make-identity", fresh_identity.to_str().expect("utf-8")]);
    trust(&pairing.agent_directory, &paired_fingerprint);
    let agent = spawn_agent(&["--body", "stand-in"], &pairing.agent_directory);
    let _ = agent_said(&agent);

    let fresh = fresh_identity.to_str().expect("utf-8");
    let paired_key = paired_identity.to_str().expect("utf-8");
    let frames: String = old_station_frames()
        .iter()
        .map(|byte| format!("{byte:02x}"))
        .collect();
    let cases: [(&str, Vec<&str>); 4] = [
        ("fresh-certificate", vec!["--identity", fresh]),
        ("no-certificate", vec![]),
        ("wrong-alpn", vec!["--identity", paired_key]),
        ("old-protocol", vec!["--identity", paired_key, "--send", &frames]),
    ];
    let mut report = Vec::new();
    for (case, extra) in cases {
        let outcome = play(&agent, case, &extra);
        let logged = agent_said(&agent);
        let refusal = logged
            .iter()
            .find(|line| line.contains("refused"))
            .cloned()
            .unwrap_or_else(|| logged.join(" | "));
        if case == "old-protocol" {
            assert!(
                outcome.connected,
                "the paired key was refused: {}",
                outcome.reason
            );
            let messages = agent_messages(&outcome.received);
            assert!(
                matches!(messages.first(), Some(AgentMessage::Hello(hello)) if hello.protocol_version == PROTOCOL_VERSION),
                "no agent Hello first: {messages:?}"
            );
            assert!(
                messages.iter().any(|message| matches!(
                    message,
                    AgentMessage::Reply(Reply::Nack {
                        id: 1,
                        reason: NackReason::VersionMismatch
                    })
                )),
                "the old station's command was not refused: {messages:?}"
            );
            assert!(
                logged.iter().any(|line| line.contains("runs another version")),
                "the agent did not log the version mismatch: {logged:?}"
            );
            report.push(format!(
                "REFUSAL old-protocol: {:.1} ms to the agent's Hello and Nack(VersionMismatch) for Arm; agent \
                 logged: {}",
                outcome.milliseconds,
                logged.join(" | ")
            ));
        } else {
            let code = outcome
                .error_code
                .unwrap_or_else(|| panic!("{case}: no close from the agent: {}", outcome.reason));
            // A TLS alert, as QUIC carries it (0x100 + alert).
            assert!((0x100..0x200).contains(&code), "{case}: error code {code:#x}");
            assert!(
                logged.iter().any(|line| line.contains("refused a connection")),
                "{case}: the agent logged no refusal: {logged:?}"
            );
            report.push(format!(
                "REFUSAL {case}: {:.1} ms, TLS alert {} ({}); agent logged: {refusal}",
                outcome.milliseconds,
                code - 0x100,
                outcome.reason
            ));
        }
    }
    for line in &report {
        println!("{line}");
    }
    drop(agent);
    let _ = std::fs::remove_dir_all(&pairing.agent_directory);
    let _ = std::fs::remove_dir_all(&identities);
}

/// A second paired station's stream: a current `Hello`, then commands that would take the robot over.
fn second_station_frames() -> Vec<u8> {
    let mut frames = Vec::new();
    let hello = Hello {
        protocol_version: PROTOCOL_VERSION,
        schema_hash: schema_hash(),
        software: "second station (aioquic)".into(),
    };
    encode_frame(&StationMessage::Hello(hello), &mut frames).expect("encodes");
    for (id, command) in [
        (1, protocol::Command::Disarm),
        (2, protocol::Command::SetWalkProgram(protocol::WalkProgram::Sit)),
    ] {
        let envelope = CommandEnvelope {
            id,
            command,
            expires_at_robot_ns: CommandEnvelope::NEVER_EXPIRES,
        };
        encode_frame(&StationMessage::Command(envelope), &mut frames).expect("encodes");
    }
    frames
}

#[test]
fn a_second_paired_client_cannot_take_the_robot_without_taking_control() {
    let pairing = paired("takeover-attempt");
    let identities = scratch_directory("takeover-identities");
    let second_identity = identities.join("second");
    let second = python(&["--make-identity", second_identity.to_str().expect("utf-8")]);
    trust(&pairing.agent_directory, &second);
    let agent = spawn_agent(&["--body", "stand-in"], &pairing.agent_directory);
    // The station in control (the project's client) arms the robot.
    let first = link_support::connect(agent.address, &pairing.station, pairing.agent, false);
    assert_eq!(
        first.wait_for_handshake(Duration::from_secs(5)),
        link::ControlState::Allowed
    );
    assert!(matches!(
        first.command(protocol::Command::Arm),
        Ok(Reply::Ack { .. })
    ));
    let _ = agent_said(&agent);

    let frames: String = second_station_frames()
        .iter()
        .map(|byte| format!("{byte:02x}"))
        .collect();
    let outcome = play(
        &agent,
        "takeover-attempt",
        &[
            "--identity",
            second_identity.to_str().expect("utf-8"),
            "--send",
            &frames,
        ],
    );
    assert!(
        outcome.connected,
        "the paired key was refused: {}",
        outcome.reason
    );
    let messages = agent_messages(&outcome.received);
    let holder = pairing.station.fingerprint().to_string();
    let told_read_only = messages.iter().any(|message| {
        matches!(message, protocol::AgentMessage::Event(protocol::AgentEvent::Control(notice))
            if !notice.in_control && notice.holder.as_deref() == Some(holder.as_str()))
    });
    assert!(
        told_read_only,
        "the second station was not told it is read-only: {messages:?}"
    );
    for id in [1, 2] {
        assert!(
            messages.iter().any(|message| matches!(
                message,
                AgentMessage::Reply(Reply::Nack {
                    id: got,
                    reason: NackReason::NotInControl { holder: Some(h) }
                }) if *got == id && *h == holder
            )),
            "command {id} of the second station was not refused naming the holder: {messages:?}"
        );
    }
    assert_eq!(
        first.latest_frame().map(|frame| frame.agent.arm),
        Some(protocol::ArmState::Armed),
        "the second station changed the robot"
    );
    assert_eq!(first.control(), link::ControlState::Allowed);
    let logged = agent_said(&agent);
    assert!(
        logged
            .iter()
            .any(|line| line.contains(&format!("station {second} is read-only"))),
        "{logged:?}"
    );
    println!(
        "REFUSAL takeover-attempt: {:.1} ms to the Nacks (NotInControl, naming the holder); agent logged: {}",
        outcome.milliseconds,
        logged.join(" | ")
    );
    drop(first);
    drop(agent);
    let _ = std::fs::remove_dir_all(&pairing.agent_directory);
    let _ = std::fs::remove_dir_all(&identities);
}
