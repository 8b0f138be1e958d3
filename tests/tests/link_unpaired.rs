//! Authentication: a station whose key the agent has not pinned is refused (and counted), and so is an
//! agent whose key the station has not pinned; neither can change the robot's state.

mod link_support;

use std::time::Duration;

use agent::body::stand_in::StandInBody;
use agent::server::{AgentSettings, RunningAgent};
use link::{ControlState, Identity, Role, TrustStore};
use link_support::{connect, wait_until};
use protocol::ArmState;
use robot::executor::ExecutorConfig;

fn agent_trusting(trust: TrustStore) -> (RunningAgent, Identity) {
    let identity = Identity::generate(Role::Agent).expect("agent identity");
    let settings = AgentSettings {
        listen: "127.0.0.1:0".parse().expect("address"),
        identity: identity.clone(),
        trust,
        executor: ExecutorConfig::default(),
    };
    (
        RunningAgent::start(Box::new(StandInBody::new()), settings).expect("agent"),
        identity,
    )
}

#[test]
fn an_unpaired_station_is_refused_and_counted() {
    let paired_station = Identity::generate(Role::Station).expect("identity");
    let stranger = Identity::generate(Role::Station).expect("identity");
    let (agent, agent_identity) = agent_trusting(TrustStore::with([paired_station.fingerprint()]));

    let refused = connect(agent.local_addr(), &stranger, agent_identity.fingerprint(), false);
    assert!(wait_until(Duration::from_secs(5), || agent
        .statistics()
        .link_drops
        .unauthenticated
        >= 1));
    assert_eq!(
        refused.wait_for_handshake(Duration::from_millis(500)),
        ControlState::NotConnected
    );
    assert!(refused.latest_frame().is_none(), "a stranger received telemetry");
    assert!(refused.command(protocol::Command::Arm).is_err());
    assert_eq!(agent.state().arm, ArmState::Disarmed);
    drop(refused);

    // The paired station on the same agent is fine.
    let accepted = connect(
        agent.local_addr(),
        &paired_station,
        agent_identity.fingerprint(),
        false,
    );
    assert_eq!(
        accepted.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    assert!(wait_until(Duration::from_secs(2), || accepted
        .latest_frame()
        .is_some()));
}

#[test]
fn a_station_refuses_an_agent_it_has_not_pinned() {
    let station = Identity::generate(Role::Station).expect("identity");
    let (agent, _) = agent_trusting(TrustStore::with([station.fingerprint()]));
    let impostor_fingerprint = Identity::generate(Role::Agent).expect("identity").fingerprint();
    let link = connect(agent.local_addr(), &station, impostor_fingerprint, false);
    // The verifier counts the refused certificate during the handshake; the connect attempt records its
    // error only after the handshake has failed, a moment later. Wait for both.
    assert!(wait_until(Duration::from_secs(5), || {
        let statistics = link.statistics();
        statistics.drops.unauthenticated >= 1 && statistics.last_error.is_some()
    }));
    assert_eq!(link.control(), ControlState::NotConnected);
    let error = link.statistics().last_error.unwrap_or_default();
    assert!(
        error.contains("presents a key this station has not paired with"),
        "{error}"
    );
    assert_eq!(
        link.statistics().failure,
        Some(link::LinkFailure::UnknownRobotKey)
    );
}

#[test]
fn an_unpaired_station_is_told_to_pair_and_backs_off() {
    let paired_station = Identity::generate(Role::Station).expect("identity");
    let stranger = Identity::generate(Role::Station).expect("identity");
    let (agent, agent_identity) = agent_trusting(TrustStore::with([paired_station.fingerprint()]));
    let refused = connect(agent.local_addr(), &stranger, agent_identity.fingerprint(), false);
    let told = wait_until(Duration::from_secs(5), || {
        refused.statistics().failure
            == Some(link::LinkFailure::NotTrusted {
                station: stranger.fingerprint().to_string(),
            })
    });
    let error = refused.statistics().last_error.unwrap_or_default();
    assert!(told, "{error}");
    assert!(
        error.contains(&format!(
            "does not trust this station (fingerprint {})",
            stranger.fingerprint()
        )),
        "{error}"
    );
    // A refusal needs a person, so the station retries at the slowest pace, not ten times a second.
    let before = agent.statistics().link_drops.unauthenticated;
    std::thread::sleep(Duration::from_secs(3));
    let retries = agent.statistics().link_drops.unauthenticated - before;
    assert!(retries <= 2, "{retries} refused attempts in 3 s");
    assert!(refused.statistics().attempts >= 1);
}

#[test]
fn nothing_at_the_address_is_reported_as_unreachable() {
    let station = Identity::generate(Role::Station).expect("identity");
    // A bound but silent UDP socket: packets arrive and nobody answers.
    let silent = std::net::UdpSocket::bind("127.0.0.1:0").expect("socket");
    let address = silent.local_addr().expect("address");
    let agent = Identity::generate(Role::Agent).expect("identity").fingerprint();
    let link = connect(address, &station, agent, false);
    assert!(
        wait_until(Duration::from_secs(8), || link.statistics().failure
            == Some(link::LinkFailure::Unreachable)),
        "{:?}",
        link.statistics().last_error
    );
    let error = link.statistics().last_error.unwrap_or_default();
    assert!(
        error.contains(&format!("the robot at {address} is unreachable")),
        "{error}"
    );
}
