//! A total outage mid-walk, made by the fault proxy's outage switch against a real in-process agent: the
//! station shows "link lost" within 1 s, the agent stops walking within 0.5 s and is seated with stiffness
//! 0 within 3 s, and after the link comes back it stays in that fallback until the operator re-arms.

mod fault_support;

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use fault_support::{Rig, gait, time_until};
use link::{ControlState, LinkState};
use protocol::{
    ArmState, Command, HipCorrection, NackReason, ProgramKind, Reply, StationDatagram, WatchdogState,
};
use tests::fault_proxy::Faults;

/// One body cycle of the stand-in (12 ms) plus the 2 ms polling step: the slack a watcher needs on top
/// of a deadline that the agent keeps to the cycle.
const CYCLE_SLACK: Duration = Duration::from_millis(14);

#[test]
fn outage_stops_the_walk_seats_the_robot_and_recovery_waits_for_arm() {
    let rig = Rig::start(Faults::none(), 40, Duration::from_secs(1));
    assert_eq!(
        rig.station.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    assert!(matches!(rig.station.command(Command::Arm), Ok(Reply::Ack { .. })));
    assert!(matches!(
        rig.station.command(Command::SetWalkProgram(gait())),
        Ok(Reply::Ack { .. })
    ));
    let keep_sending = AtomicBool::new(true);
    std::thread::scope(|scope| {
        // The station core's convention: a (zero) correction every 50 ms keeps the walk alive.
        scope.spawn(|| {
            let mut sequence = 0;
            while keep_sending.load(Ordering::Relaxed) {
                sequence += 1;
                let correction = StationDatagram::Correction {
                    sequence,
                    correction: HipCorrection::default(),
                    valid_for_ms: 150,
                };
                let _ = rig.station.send_datagram(&correction);
                std::thread::sleep(Duration::from_millis(50));
            }
        });
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| outage_and_recovery(&rig)));
        keep_sending.store(false, Ordering::Relaxed);
        if let Err(panic) = result {
            std::panic::resume_unwind(panic);
        }
    });
}

// A test helper outside `#[test]`, which clippy cannot tell from production code: failing loudly is its job.
#[allow(clippy::panic)]
fn outage_and_recovery(rig: &Rig) {
    // Walking for a while first, with the link healthy.
    std::thread::sleep(Duration::from_millis(500));
    assert_eq!(rig.agent.state().program, ProgramKind::Gait);
    assert_eq!(rig.station.statistics().health.state, LinkState::Up);

    rig.proxy.set_outage(true);
    let outage = Instant::now();
    let mut lost_after = None;
    let mut stopped_after = None;
    let mut seated_after = None;
    while outage.elapsed() < Duration::from_secs(4) && seated_after.is_none() {
        let elapsed = outage.elapsed();
        if lost_after.is_none() && rig.station.statistics().health.state == LinkState::Lost {
            lost_after = Some(elapsed);
        }
        let state = rig.agent.state();
        if stopped_after.is_none() && state.program != ProgramKind::Gait {
            stopped_after = Some(elapsed);
        }
        let relaxed = rig.body_log().last.is_some_and(|actuation| {
            actuation
                .stiffness
                .to_lola_array()
                .iter()
                .all(|value| *value == 0.0)
        });
        if state.watchdog == WatchdogState::Seated && relaxed {
            seated_after = Some(elapsed);
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    eprintln!(
        "outage: link lost after {lost_after:?}, walk stopped after {stopped_after:?}, seated with stiffness 0 after {seated_after:?}"
    );
    let lost_after = lost_after.expect("the station never showed the link lost");
    assert!(
        lost_after <= Duration::from_secs(1),
        "link lost shown after {lost_after:?}"
    );
    let stopped_after = stopped_after.expect("the agent never stopped walking");
    assert!(
        stopped_after <= Duration::from_millis(500) + CYCLE_SLACK,
        "walking stopped {stopped_after:?} into the outage"
    );
    let seated_after = seated_after.expect("the agent never sat down with stiffness 0");
    assert!(
        seated_after <= Duration::from_secs(3),
        "seated after {seated_after:?}"
    );

    // The link comes back: the station sees it, and the robot stays seated and relaxed until re-armed.
    rig.proxy.set_outage(false);
    let back = time_until(Duration::from_secs(8), || {
        let statistics = rig.station.statistics();
        statistics.health.state == LinkState::Up && statistics.control == ControlState::Allowed
    });
    eprintln!("outage over: link up and control allowed again after {back:?}");
    assert!(
        back.is_some(),
        "the station did not recover: {:?}",
        rig.station.statistics()
    );
    let watch_until = Instant::now() + Duration::from_secs(1);
    while Instant::now() < watch_until {
        let state = rig.agent.state();
        assert_eq!(state.watchdog, WatchdogState::Seated, "{state:?}");
        assert!(
            matches!(state.program, ProgramKind::Sit | ProgramKind::Relaxed),
            "{state:?}"
        );
        std::thread::sleep(Duration::from_millis(10));
    }
    let body = rig.body_log();
    let stiffness = body.last.map(|actuation| actuation.stiffness.to_lola_array());
    assert!(
        stiffness.is_some_and(|values| values.iter().all(|value| *value == 0.0)),
        "{body:?}"
    );
    // Walking is refused while in fallback; only Arm leaves it.
    match rig.station.command(Command::SetWalkProgram(gait())) {
        Ok(Reply::Nack {
            reason: NackReason::NotArmed,
            ..
        }) => {}
        other => panic!("walking in fallback must be refused as NotArmed, got {other:?}"),
    }
    assert!(matches!(rig.station.command(Command::Arm), Ok(Reply::Ack { .. })));
    let state = rig.agent.state();
    assert_eq!(
        (state.arm, state.watchdog),
        (ArmState::Armed, WatchdogState::Nominal),
        "{state:?}"
    );
    assert_eq!((body.non_finite, body.out_of_limits), (0, 0), "{body:?}");
}
