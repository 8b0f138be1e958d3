//! Heartbeats come from the station's control loop, not from its network task. An agent (stand-in body)
//! in this process, the station's session driver on the wall clock with the station's own link settings;
//! the robot is armed and walking. Then the control loop is frozen (this thread stops running cycles)
//! while the process and the link's network task keep running. The agent must hold a stand within 0.5 s
//! (no more valid setpoints) and then sit down (no more heartbeats): were the heartbeats the network
//! task's, it would stand forever with stiff legs while nobody controls it.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::{Duration, Instant};

use agent::body::stand_in::StandInBody;
use agent::server::{AgentSettings, RunningAgent};
use control::station::{OperatorEvent, Station};
use link::{BlockingStationLink, ControlState, Identity, Role, TrustStore};
use protocol::{ProgramKind, WatchdogState};
use robot::executor::ExecutorConfig;
use session::{RemoteRobot, Session, WallClock};
use station::setup::{GaitTiming, WalkChoice, station_config_at};

/// The time the agent may take to stop a walk after the control loop's last cycle.
const HOLD_BUDGET: Duration = Duration::from_millis(500);

#[test]
fn a_frozen_control_loop_stops_the_walk_within_half_a_second_and_then_sits_the_robot() {
    let agent_identity = Identity::generate(Role::Agent).expect("agent identity");
    let station_identity = Identity::generate(Role::Station).expect("station identity");
    let agent = RunningAgent::start(
        Box::new(StandInBody::new()),
        AgentSettings {
            listen: SocketAddr::from(([127, 0, 0, 1], 0)),
            identity: agent_identity.clone(),
            trust: TrustStore::with([station_identity.fingerprint()]),
            executor: ExecutorConfig::default(),
        },
    )
    .expect("agent");
    let link = Arc::new(
        BlockingStationLink::start(station::link_client::station_settings(
            agent.local_addr(),
            station_identity,
            TrustStore::with([agent_identity.fingerprint()]),
        ))
        .expect("link"),
    );
    assert_eq!(
        link.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    let config = station_config_at(&WalkChoice::Gait, GaitTiming::Ordinary).expect("station config");
    let robot = RemoteRobot::new(Arc::clone(&link)).expect("remote robot");
    let mut session = Session::new(robot, WallClock::start(), Station::new(config));

    // Arm, then walk, and run the loop until the agent reports a walk with a nominal watchdog for 1 s.
    let deadline = Instant::now() + Duration::from_secs(10);
    let mut walking_since = None;
    let mut cycles = 0u32;
    while Instant::now() < deadline {
        let events: &[OperatorEvent] = match cycles {
            0 => &[OperatorEvent::Arm],
            25 => &[OperatorEvent::Walk],
            _ => &[],
        };
        session.cycle(events, None);
        cycles += 1;
        let walking = link.latest_frame().is_some_and(|frame| {
            frame.agent.program == ProgramKind::Gait && frame.agent.watchdog == WatchdogState::Nominal
        });
        walking_since = match (walking, walking_since) {
            (true, None) => Some(Instant::now()),
            (true, since) => since,
            (false, _) => None,
        };
        if walking_since.is_some_and(|since| since.elapsed() >= Duration::from_secs(1)) {
            break;
        }
    }
    assert!(
        walking_since.is_some_and(|since| since.elapsed() >= Duration::from_secs(1)),
        "the robot never walked for 1 s: {:?}",
        link.latest_frame().map(|frame| frame.agent)
    );

    // Freeze the control loop: no more cycles, while the network task keeps receiving frames.
    let frozen = Instant::now();
    let mut held_after = None;
    let mut sitting_after = None;
    let mut frames_during_freeze = 0u64;
    let mut last_sequence = link.latest_frame().map(|frame| frame.sequence);
    while frozen.elapsed() < Duration::from_secs(4) && sitting_after.is_none() {
        std::thread::sleep(Duration::from_millis(2));
        let Some(frame) = link.latest_frame() else {
            continue;
        };
        if Some(frame.sequence) != last_sequence {
            frames_during_freeze += 1;
            last_sequence = Some(frame.sequence);
        }
        match frame.agent.watchdog {
            WatchdogState::HoldingStand if held_after.is_none() => held_after = Some(frozen.elapsed()),
            WatchdogState::SittingDown | WatchdogState::Seated => {
                held_after.get_or_insert(frozen.elapsed());
                sitting_after = Some(frozen.elapsed());
            }
            _ => {}
        }
    }
    println!(
        "HEARTBEAT-FREEZE: held a stand {held_after:?} and sat down {sitting_after:?} after the control \
         loop froze; {frames_during_freeze} frames reached the frozen station's link meanwhile"
    );
    let held_after = held_after.expect("the agent never held a stand after the control loop froze");
    assert!(
        held_after <= HOLD_BUDGET,
        "the walk stopped {held_after:?} after the freeze, over {HOLD_BUDGET:?}"
    );
    assert!(
        frames_during_freeze > 50,
        "the link's network task did not keep running during the freeze ({frames_during_freeze} frames)"
    );
    let sitting_after = sitting_after.expect(
        "the agent kept standing with stiff legs: its watchdog was fed by something other than the \
         control loop",
    );
    assert!(sitting_after > held_after, "{sitting_after:?} <= {held_after:?}");
    drop(session);
    drop(link);
    drop(agent);
}
