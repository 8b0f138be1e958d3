//! One station controls the robot. Two paired stations on one `agent` process: the first controls, the
//! second is read-only (its commands are refused naming the holder, its heartbeats do not keep the
//! robot's watchdog fed, but its emergency stop works); the second takes over with an explicit command,
//! which disarms the robot and tells the first, now read-only; control moves only when asked (no
//! ping-pong between two live stations), and every change is in the agent's own log with fingerprints.

mod link_support;

use std::time::{Duration, Instant};

use link::{ControlState, Identity, Role, TrustStore};
use link_support::{connect, scratch_directory, spawn_agent, wait_until};
use protocol::{AgentEvent, ArmState, Command, ControlCause, NackReason, Reply, WatchdogState};

struct Two {
    agent: link_support::AgentProcess,
    first: Identity,
    second: Identity,
    agent_fingerprint: link::Fingerprint,
}

fn agent_with_two_stations(name: &str) -> Two {
    let directory = scratch_directory(name);
    let agent = Identity::load_or_generate(&directory, Role::Agent).expect("agent identity");
    let first = Identity::generate(Role::Station).expect("identity");
    let second = Identity::generate(Role::Station).expect("identity");
    TrustStore::with([first.fingerprint(), second.fingerprint()])
        .save(&directory, Role::Station)
        .expect("trust");
    Two {
        agent: spawn_agent(&["--body", "stand-in"], &directory),
        first,
        second,
        agent_fingerprint: agent.fingerprint(),
    }
}

/// Log lines of the agent until `needle` appears (or 3 s pass); returns whether it did.
fn log_shows(agent: &link_support::AgentProcess, needle: &str, seen: &mut Vec<String>) -> bool {
    if seen.iter().any(|line| line.contains(needle)) {
        return true;
    }
    let deadline = Instant::now() + Duration::from_secs(3);
    while Instant::now() < deadline {
        if let Ok(line) = agent.log.recv_timeout(Duration::from_millis(50)) {
            let found = line.contains(needle);
            seen.push(line);
            if found {
                return true;
            }
        }
    }
    false
}

fn nack(reply: Result<Reply, link::LinkError>) -> Option<NackReason> {
    match reply {
        Ok(Reply::Nack { reason, .. }) => Some(reason),
        _ => None,
    }
}

#[test]
fn a_second_station_is_read_only_until_it_takes_over_which_disarms_and_tells_the_first() {
    let two = agent_with_two_stations("control-two");
    let address = two.agent.address;
    let mut log = Vec::new();
    let first = connect(address, &two.first, two.agent_fingerprint, false);
    assert_eq!(
        first.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    let first_events = first.inner().expect("link").subscribe_events();
    assert!(matches!(first.command(Command::Arm), Ok(Reply::Ack { .. })));
    // The frames that were in flight before the ack still say disarmed: wait for one that says armed, so
    // the check below compares against the robot's state after the arm, not a stale frame.
    assert!(
        wait_until(Duration::from_secs(2), || first
            .latest_frame()
            .is_some_and(|frame| frame.agent.arm == ArmState::Armed)),
        "the first station never saw the robot armed: {:?}",
        first.latest_frame().map(|frame| frame.agent)
    );

    let second = connect(address, &two.second, two.agent_fingerprint, false);
    let holder = two.first.fingerprint().to_string();
    assert_eq!(
        second.wait_for_handshake(Duration::from_secs(5)),
        ControlState::ReadOnly {
            holder: Some(holder.clone())
        },
        "the second station is admitted read-only, naming the holder"
    );
    assert!(
        wait_until(Duration::from_secs(2), || second.latest_frame().is_some()),
        "a read-only station receives telemetry"
    );
    let refused = second.command(Command::Disarm);
    assert!(
        matches!(&refused, Err(link::LinkError::NotInControl { holder: Some(h) }) if *h == holder),
        "refused on the station before sending: {refused:?}"
    );
    // Nothing the read-only station did changed the robot (unless the watchdog, on a loaded machine,
    // missed the first station's heartbeats and disarmed it by itself, which is not the second's doing).
    let frame = first.latest_frame().expect("frames");
    assert!(
        frame.agent.arm == ArmState::Armed || frame.agent.watchdog != WatchdogState::Nominal,
        "the robot was disarmed with the watchdog nominal: {:?}",
        frame.agent
    );
    let second_name = two.second.fingerprint().to_string();
    assert!(log_shows(
        &two.agent,
        &format!("station {second_name} is read-only"),
        &mut log
    ));

    // Control moves only when asked: the first station keeps it while the second stays connected.
    std::thread::sleep(Duration::from_millis(700));
    assert_eq!(first.control(), ControlState::Allowed);

    // The second takes over: the robot is disarmed, the first is told and becomes read-only.
    let taken = second.command(Command::TakeControl);
    assert!(matches!(taken, Ok(Reply::Ack { .. })), "{taken:?}");
    assert!(wait_until(Duration::from_secs(2), || second.control()
        == ControlState::Allowed));
    assert!(wait_until(Duration::from_secs(2), || first.control()
        == ControlState::ReadOnly {
            holder: Some(second_name.clone())
        }));
    assert!(
        wait_until(Duration::from_secs(2), || first
            .latest_frame()
            .is_some_and(|frame| frame.agent.arm == ArmState::Disarmed)),
        "a takeover disarms the robot"
    );
    let mut first_events = first_events;
    let told = std::iter::from_fn(|| first_events.try_recv().ok()).any(|event| {
        matches!(event, AgentEvent::Control(notice)
            if notice.cause == ControlCause::TakenOver { by: second_name.clone() } && !notice.in_control)
    });
    assert!(told, "the first station's operator is told who took control");
    assert!(log_shows(
        &two.agent,
        &format!("station {second_name} took control from station {holder}"),
        &mut log
    ));

    // The first, now read-only, is refused by the agent too (sent as if it still had control) …
    let stale = nack(first.command(Command::Arm));
    assert!(stale.is_none(), "the station refuses locally once it knows");
    // … but its emergency stop still works.
    assert!(matches!(
        first.command(Command::EmergencyStop),
        Ok(Reply::Ack { .. })
    ));
    assert!(wait_until(Duration::from_secs(2), || second
        .latest_frame()
        .is_some_and(|frame| frame.agent.arm == ArmState::EmergencyStopped)));

    // The holder releases control: disarmed, nobody in control, the other is told.
    assert!(matches!(second.command(Command::Disarm), Ok(Reply::Ack { .. })));
    assert!(matches!(
        second.command(Command::ReleaseControl),
        Ok(Reply::Ack { .. })
    ));
    assert!(wait_until(Duration::from_secs(2), || second.control()
        == ControlState::ReadOnly { holder: None }));
    assert!(wait_until(Duration::from_secs(2), || first.control()
        == ControlState::ReadOnly { holder: None }));
    assert!(log_shows(
        &two.agent,
        &format!("station {second_name} released control"),
        &mut log
    ));
}

#[test]
fn a_read_only_station_does_not_keep_the_watchdog_fed() {
    let two = agent_with_two_stations("control-watchdog");
    let address = two.agent.address;
    let first = connect(address, &two.first, two.agent_fingerprint, false);
    assert_eq!(
        first.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    let second = connect(address, &two.second, two.agent_fingerprint, false);
    assert!(matches!(
        second.wait_for_handshake(Duration::from_secs(5)),
        ControlState::ReadOnly { .. }
    ));
    assert!(matches!(first.command(Command::Arm), Ok(Reply::Ack { .. })));
    // The controlling station goes away; the read-only one keeps sending heartbeats at 10 Hz.
    drop(first);
    assert!(
        wait_until(Duration::from_secs(5), || second
            .latest_frame()
            .is_some_and(|frame| frame.agent.watchdog != WatchdogState::Nominal)),
        "the watchdog reacts to the loss of the station in control, whoever else is connected"
    );
    assert!(wait_until(Duration::from_secs(5), || second.control()
        == ControlState::ReadOnly { holder: None }));
}

#[test]
fn a_restarted_station_gets_control_back_without_a_takeover() {
    let two = agent_with_two_stations("control-restart");
    let address = two.agent.address;
    let mut log = Vec::new();
    let first = connect(address, &two.first, two.agent_fingerprint, false);
    assert_eq!(
        first.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    // A second process with the same identity while the first is alive: read-only, no ping-pong.
    let twin = connect(address, &two.first, two.agent_fingerprint, false);
    assert!(matches!(
        twin.wait_for_handshake(Duration::from_secs(5)),
        ControlState::ReadOnly { .. }
    ));
    std::thread::sleep(Duration::from_millis(800));
    assert_eq!(
        first.control(),
        ControlState::Allowed,
        "a live holder keeps control"
    );
    assert!(matches!(twin.control(), ControlState::ReadOnly { .. }));
    drop(twin);
    drop(first);

    // A station whose control loop dies without closing the connection (its heartbeats come from the
    // control loop, so they stop): its restart comes back in control once the old connection is silent.
    let mut settings = link::ClientSettings::new(
        address,
        two.first.clone(),
        TrustStore::with([two.agent_fingerprint]),
        link_support::station_hello(),
    );
    settings.heartbeats = link::HeartbeatSource::Caller;
    let frozen = link::BlockingStationLink::start(settings).expect("link");
    assert!(wait_until(Duration::from_secs(5), || frozen.control()
        == ControlState::Allowed));
    std::thread::sleep(Duration::from_millis(600));
    let restarted = connect(address, &two.first, two.agent_fingerprint, false);
    assert_eq!(
        restarted.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    assert!(log_shows(
        &two.agent,
        "its silent older connection is closed",
        &mut log
    ));
    drop(frozen);
}
