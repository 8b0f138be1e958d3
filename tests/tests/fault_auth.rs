//! Authentication under attack, through the fault proxy against a real agent: tampered packets, replayed
//! packets (QUIC packets re-injected, and a command identifier reused), unauthenticated stations and
//! datagrams, an impostor agent, and no key material in anything the agent or the station prints.

mod fault_support;
// Shared with the link tests; its helpers fail loudly outside `#[test]`, which clippy cannot tell apart.
#[allow(clippy::panic, clippy::zombie_processes)]
mod link_support;

use std::net::UdpSocket;
use std::time::Duration;

use fault_support::{Rig, agent_behind_proxy, station_hello, station_link, time_until};
use link::{ControlState, Identity, Role};
use protocol::{
    AgentMessage, ArmState, Command, CommandEnvelope, NackReason, Reply, StationMessage, WalkProgram,
};
use robot::executor::{Executor, ExecutorConfig};
use tests::fault_proxy::{Direction, Faults};

#[test]
fn tampered_packets_change_nothing() {
    let rig = Rig::start(Faults::none(), 50, Duration::from_millis(800));
    assert_eq!(
        rig.station.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    rig.proxy
        .set_direction_faults(
            Direction::ToAgent,
            Faults {
                corruption: 1.0,
                ..Faults::none()
            },
        )
        .expect("faults");
    // Packets the relay took in before the switch go out clean. The relay sends in arrival order (no delay
    // is configured), so once one tampered packet has gone out, every earlier clean one has too.
    let switched = time_until(Duration::from_secs(3), || {
        rig.proxy.counts().to_agent.forwarded_tampered > 0
    });
    assert!(
        switched.is_some(),
        "no tampered packet was relayed: {:?}",
        rig.proxy.counts()
    );
    let before = rig.proxy.counts().to_agent;
    // Every packet towards the agent now has one bit flipped: QUIC's AEAD must refuse all of them.
    let reply = rig.station.command(Command::Arm);
    assert!(
        reply.is_err(),
        "a command carried only by tampered packets got {reply:?}"
    );
    assert_eq!(rig.agent.state().arm, ArmState::Disarmed);
    let counts = rig.proxy.counts();
    assert!(counts.to_agent.corrupted > 0, "{counts:?}");
    assert_eq!(
        counts.to_agent.forwarded - before.forwarded,
        counts.to_agent.forwarded_tampered - before.forwarded_tampered,
        "every packet relayed since the switch was tampered: {counts:?}"
    );
    let body = rig.body_log();
    assert_eq!((body.non_finite, body.out_of_limits), (0, 0), "{body:?}");
}

/// A command the station gave up on must not run later. QUIC retransmits the stream data once the path is
/// clean, so this holds only because the envelope expires on the robot clock no later than the station's
/// timeout, and the agent refuses it as `Expired` when it finally arrives.
#[test]
fn an_abandoned_command_is_never_executed_later() {
    let rig = Rig::start(Faults::none(), 55, Duration::from_millis(500));
    assert_eq!(
        rig.station.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    // The expiry needs the robot clock, which the first heartbeat echo gives.
    let clock = time_until(Duration::from_secs(2), || {
        rig.station.statistics().health.robot_clock_offset_ns.is_some()
    });
    assert!(clock.is_some(), "no heartbeat echo");
    rig.proxy.set_outage(true);
    let reply = rig.station.command(Command::Arm);
    assert!(matches!(reply, Err(link::LinkError::Timeout { .. })), "{reply:?}");
    rig.proxy.set_outage(false);
    // QUIC does deliver the abandoned Arm once the path is clean; the agent must refuse it.
    let refused = time_until(Duration::from_secs(5), || {
        rig.agent.statistics().executor.expired_commands == 1
    });
    assert!(refused.is_some(), "the abandoned Arm never reached the agent");
    assert_eq!(rig.agent.state().arm, ArmState::Disarmed);
    // And the link is still usable for a fresh command.
    assert!(matches!(rig.station.command(Command::Arm), Ok(Reply::Ack { .. })));
}

#[test]
fn replayed_packets_and_identifiers_are_rejected() {
    let rig = Rig::start(Faults::none(), 51, Duration::from_secs(1));
    assert_eq!(
        rig.station.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    rig.proxy.set_capture(Direction::ToAgent, true);
    assert!(matches!(rig.station.command(Command::Arm), Ok(Reply::Ack { .. })));
    assert!(matches!(
        rig.station.command(Command::SetWalkProgram(WalkProgram::Stand)),
        Ok(Reply::Ack { .. })
    ));
    assert!(matches!(
        rig.station.command(Command::Disarm),
        Ok(Reply::Ack { .. })
    ));
    rig.proxy.set_capture(Direction::ToAgent, false);
    // Re-inject every packet of that exchange, Arm included, into the live connection.
    let replayed = rig.proxy.replay_captured(Direction::ToAgent);
    assert!(replayed >= 3, "captured {replayed} packets");
    let armed = time_until(Duration::from_millis(500), || {
        rig.agent.state().arm != ArmState::Disarmed
    });
    assert_eq!(armed, None, "a replayed packet re-armed the agent");
    assert_eq!(rig.agent.statistics().executor.refused_commands, 0);
    assert_eq!(rig.proxy.counts().to_agent.replayed as usize, replayed);
    // The link survives the replay attempt.
    assert!(matches!(
        rig.station.command(Command::SetWalkProgram(WalkProgram::Stand)),
        Ok(Reply::Ack { .. })
    ));

    // At the command layer: an identifier that is not larger than the last one is refused.
    let mut executor = Executor::new(ExecutorConfig::default());
    let now = Duration::from_millis(10);
    assert!(matches!(
        executor.handle_message(now, StationMessage::Hello(station_hello())),
        AgentMessage::Hello(_)
    ));
    let envelope = |id, command| {
        StationMessage::Command(CommandEnvelope {
            id,
            command,
            expires_at_robot_ns: CommandEnvelope::NEVER_EXPIRES,
        })
    };
    let reply = executor.handle_message(now, envelope(5, Command::Arm));
    assert_eq!(reply, AgentMessage::Reply(Reply::Ack { id: 5 }));
    let reply = executor.handle_message(now, envelope(6, Command::Disarm));
    assert_eq!(reply, AgentMessage::Reply(Reply::Ack { id: 6 }));
    let reply = executor.handle_message(now, envelope(5, Command::Arm));
    assert_eq!(
        reply,
        AgentMessage::Reply(Reply::Nack {
            id: 5,
            reason: NackReason::StaleIdentifier { last: 6 }
        })
    );
    assert_eq!(executor.state().arm, ArmState::Disarmed);
}

#[test]
fn unauthenticated_stations_and_datagrams_are_refused() {
    let (agent, proxy, body, paired_station, agent_identity) = agent_behind_proxy(Faults::none(), 52);
    // A station with a key the agent never paired, through the proxy.
    let stranger = Identity::generate(Role::Station).expect("identity");
    let intruder = station_link(
        proxy.local_addr(),
        &stranger,
        &agent_identity,
        Duration::from_secs(1),
    );
    let refused = time_until(Duration::from_secs(5), || {
        agent.statistics().link_drops.unauthenticated > 0
    });
    assert!(refused.is_some(), "{:?}", agent.statistics());
    assert_eq!(intruder.control(), ControlState::NotConnected);
    assert!(intruder.command(Command::Arm).is_err());
    drop(intruder);
    // Bare UDP garbage at the agent's QUIC socket, bypassing everything.
    let garbage = UdpSocket::bind("127.0.0.1:0").expect("socket");
    let mut value = 0x1234_5678_u32;
    for length in 1..200usize {
        let bytes: Vec<u8> = (0..length)
            .map(|_| {
                value = value.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
                (value >> 24) as u8
            })
            .collect();
        let _ = garbage.send_to(&bytes, agent.local_addr());
    }
    assert_eq!(agent.state().arm, ArmState::Disarmed);
    assert_eq!(agent.statistics().connections, 0);
    // The paired station still gets in.
    let station = station_link(
        proxy.local_addr(),
        &paired_station,
        &agent_identity,
        Duration::from_secs(1),
    );
    assert_eq!(
        station.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    assert!(matches!(station.command(Command::Arm), Ok(Reply::Ack { .. })));
    let log = body.lock().map(|log| log.clone()).unwrap_or_default();
    assert_eq!((log.non_finite, log.out_of_limits), (0, 0), "{log:?}");
}

#[test]
fn a_station_refuses_an_impostor_agent() {
    let (agent, proxy, _body, station_identity, _agent_identity) = agent_behind_proxy(Faults::none(), 53);
    let impostor_expected = Identity::generate(Role::Agent).expect("identity");
    // The station pins a different agent key than the one this agent presents.
    let station = station_link(
        proxy.local_addr(),
        &station_identity,
        &impostor_expected,
        Duration::from_secs(1),
    );
    let refused = time_until(Duration::from_secs(3), || {
        station.statistics().drops.unauthenticated > 0
    });
    assert!(refused.is_some(), "{:?}", station.statistics());
    assert_eq!(station.control(), ControlState::NotConnected);
    assert_eq!(agent.statistics().connections, 0);
}

/// Every run of `window` consecutive key bytes, hex-encoded.
fn key_fragments(key: &[u8], window: usize) -> Vec<String> {
    key.windows(window)
        .map(|bytes| bytes.iter().map(|byte| format!("{byte:02x}")).collect())
        .collect()
}

#[test]
fn no_key_material_in_agent_or_station_output() {
    let pairing = link_support::paired("fault-keys");
    let agent = link_support::spawn_agent(&["--body", "sim"], &pairing.agent_directory);
    let proxy = tests::fault_proxy::FaultProxy::start(agent.address, Faults::loss(0.1), 54).expect("proxy");
    let station = link_support::connect(proxy.local_addr(), &pairing.station, pairing.agent, false);
    assert_eq!(
        station.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    assert!(matches!(station.command(Command::Arm), Ok(Reply::Ack { .. })));
    // Provoke the agent's refusal log line with an unpaired station. It connects directly: the proxy
    // serves one station at a time.
    let stranger = Identity::generate(Role::Station).expect("identity");
    let intruder = link_support::connect(agent.address, &stranger, pairing.agent, false);
    let mut agent_output = String::new();
    let deadline = std::time::Instant::now() + Duration::from_secs(8);
    while !agent_output.contains("refused a connection") && std::time::Instant::now() < deadline {
        if let Ok(line) = agent.log.recv_timeout(Duration::from_millis(50)) {
            agent_output.push_str(&line);
            agent_output.push('\n');
        }
    }
    let mut printed = format!(
        "{:?}\n{:?}\n{:?}\n{:?}\n{agent_output}",
        station.statistics(),
        intruder.statistics(),
        pairing.station,
        stranger
    );
    drop(intruder);
    drop(station);
    let mut process = agent;
    // Stop it, then read everything else it printed.
    let _ = process.child.kill();
    let _ = process.child.wait();
    while let Ok(line) = process.log.recv_timeout(Duration::from_millis(200)) {
        printed.push_str(&line);
        printed.push('\n');
    }
    // (spawn_agent consumed the "listening on" line; the refusal is printed after it.)
    assert!(
        printed.contains("refused a connection"),
        "the agent's log was not captured: {printed}"
    );
    let agent_key = std::fs::read(pairing.agent_directory.join("agent-key.der")).expect("agent key file");
    assert!(agent_key.len() > 32);
    let lowercase = printed.to_lowercase();
    for fragment in key_fragments(&agent_key, 8) {
        assert!(
            !lowercase.contains(&fragment),
            "agent key bytes {fragment} appear in the output"
        );
    }
    assert!(!printed.contains("PRIVATE KEY"), "{printed}");
    assert!(
        printed.contains("<redacted>"),
        "identities print redacted: {printed}"
    );
}
