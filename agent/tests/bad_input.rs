//! Bad input on a real, authenticated connection: garbage, truncated, oversized and wrong-version
//! datagrams and stream frames, and replayed command identifiers. Each is dropped and counted per link, and
//! none changes the robot's state.

use std::sync::Arc;
use std::time::Duration;

use agent::body::stand_in::StandInBody;
use agent::server::{AgentSettings, RunningAgent};
use link::channel::{MessageReader, MessageWriter};
use link::{DropCounters, Identity, Role, TrustStore, transport};
use protocol::wire::{self, WIRE_VERSION};
use protocol::{
    AgentMessage, ArmState, Command, CommandEnvelope, Hello, NackReason, PROTOCOL_VERSION, Reply,
    StationDatagram, StationMessage, schema_hash,
};
use robot::executor::ExecutorConfig;

fn hello() -> Hello {
    Hello {
        protocol_version: PROTOCOL_VERSION,
        schema_hash: schema_hash(),
        software: "raw test client".into(),
    }
}

async fn reply(reader: &mut MessageReader<AgentMessage>) -> Result<Reply, String> {
    loop {
        match tokio::time::timeout(Duration::from_secs(2), reader.next()).await {
            Ok(Ok(Some(AgentMessage::Reply(reply)))) => return Ok(reply),
            Ok(Ok(Some(_))) => continue,
            other => return Err(format!("no reply: {other:?}")),
        }
    }
}

#[test]
fn bad_input_is_dropped_counted_and_changes_nothing() {
    let station = Identity::generate(Role::Station).expect("identity");
    let agent_identity = Identity::generate(Role::Agent).expect("identity");
    let agent = RunningAgent::start(
        Box::new(StandInBody::new()),
        AgentSettings {
            listen: "127.0.0.1:0".parse().expect("address"),
            identity: agent_identity.clone(),
            trust: TrustStore::with([station.fingerprint()]),
            executor: ExecutorConfig::default(),
        },
    )
    .expect("agent");
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("runtime");
    runtime.block_on(async {
        let counters = Arc::new(DropCounters::default());
        let config = transport::client_config(
            &station,
            TrustStore::with([agent_identity.fingerprint()]),
            &counters,
        )
        .expect("client config");
        let endpoint = transport::client_endpoint(agent.local_addr()).expect("endpoint");
        let connection = endpoint
            .connect_with(config, agent.local_addr(), transport::SERVER_NAME)
            .expect("connect")
            .await
            .expect("handshake");
        let (send, receive) = connection.open_bi().await.expect("stream");
        let mut writer = MessageWriter::<StationMessage>::new(send);
        let mut reader = MessageReader::<AgentMessage>::new(receive, Arc::clone(&counters));

        // Before the handshake, commands are refused.
        writer
            .send(&StationMessage::Command(CommandEnvelope {
                id: 1,
                command: Command::Arm,
                expires_at_robot_ns: CommandEnvelope::NEVER_EXPIRES,
            }))
            .await
            .expect("send");
        assert_eq!(
            reply(&mut reader).await.expect("reply"),
            Reply::Nack {
                id: 1,
                reason: NackReason::HandshakeRequired
            }
        );
        writer.send(&StationMessage::Hello(hello())).await.expect("hello");
        writer
            .send(&StationMessage::Command(CommandEnvelope {
                id: 2,
                command: Command::Arm,
                expires_at_robot_ns: CommandEnvelope::NEVER_EXPIRES,
            }))
            .await
            .expect("send");
        assert_eq!(reply(&mut reader).await.expect("reply"), Reply::Ack { id: 2 });

        // Datagrams: garbage, empty, wrong version, truncated, oversized.
        let mut heartbeat = Vec::new();
        wire::encode(
            &StationDatagram::Heartbeat {
                sequence: 1,
                station_time_ns: 0,
            },
            &mut heartbeat,
        )
        .expect("encode");
        let bad: Vec<Vec<u8>> = vec![
            vec![WIRE_VERSION, 0x05, 0x00],
            vec![],
            [&[WIRE_VERSION + 7][..], &heartbeat[1..]].concat(),
            heartbeat[..2].to_vec(),
            vec![WIRE_VERSION; 400],
        ];
        for datagram in bad {
            connection.send_datagram(datagram.into()).expect("datagram");
        }
        // Stream: a correctly framed but undecodable body is skipped, and the stream stays usable.
        let mut stream_garbage = 3u32.to_le_bytes().to_vec();
        stream_garbage.extend_from_slice(&[WIRE_VERSION, 0x07, 0x00]);
        writer_raw(&mut writer, &stream_garbage).await;
        // A replayed identifier is refused and the Disarm it carries does not happen.
        writer
            .send(&StationMessage::Command(CommandEnvelope {
                id: 2,
                command: Command::Disarm,
                expires_at_robot_ns: CommandEnvelope::NEVER_EXPIRES,
            }))
            .await
            .expect("send");
        assert_eq!(
            reply(&mut reader).await.expect("reply"),
            Reply::Nack {
                id: 2,
                reason: NackReason::StaleIdentifier { last: 2 }
            }
        );
        writer
            .send(&StationMessage::Command(CommandEnvelope {
                id: 3,
                command: Command::SetWalkProgram(protocol::WalkProgram::Stand),
                expires_at_robot_ns: CommandEnvelope::NEVER_EXPIRES,
            }))
            .await
            .expect("send");
        assert_eq!(reply(&mut reader).await.expect("reply"), Reply::Ack { id: 3 });
        tokio::time::sleep(Duration::from_millis(200)).await;
    });
    let statistics = agent.statistics();
    let drops = statistics.link_drops;
    assert!(drops.garbage >= 2, "{drops:?}");
    assert!(drops.truncated >= 2, "{drops:?}");
    assert!(drops.wrong_version >= 1, "{drops:?}");
    assert!(drops.oversized >= 1, "{drops:?}");
    assert!(
        statistics.executor.refused_commands >= 2,
        "{:?}",
        statistics.executor
    );
    assert_eq!(
        agent.state().arm,
        ArmState::Armed,
        "a replayed Disarm changed the state"
    );
}

/// Write raw bytes on the command stream through the writer's framing-free path.
async fn writer_raw(writer: &mut MessageWriter<StationMessage>, bytes: &[u8]) {
    writer.send_raw(bytes).await.expect("raw write");
}
