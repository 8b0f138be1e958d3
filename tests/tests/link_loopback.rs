//! End to end on real sockets: a station connects to `agent --body sim` on 127.0.0.1, arms it, walks it
//! with live corrections, and receives frames at the body's rate.

mod link_support;

use std::time::{Duration, Instant};

use link::ControlState;
use link_support::{connect, paired, spawn_agent, wait_until};
use protocol::{ArmState, Command, GaitTag, HipCorrection, ProgramKind, Reply, StationDatagram, WalkProgram};

fn gait() -> WalkProgram {
    WalkProgram::Gait {
        tag: GaitTag::Flat,
        // The paper's Table 2 gait: slow enough that any test machine keeps up.
        parameters: control::gait::parameters::paper_parameters(),
    }
}

#[test]
fn a_station_arms_walks_and_receives_frames_at_the_body_rate() {
    let pairing = paired("loopback");
    let agent = spawn_agent(&["--body", "sim"], &pairing.agent_directory);
    let station = connect(agent.address, &pairing.station, pairing.agent, false);
    assert_eq!(
        station.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );

    assert!(matches!(
        station.command(Command::Arm).expect("reply"),
        Reply::Ack { .. }
    ));
    assert!(matches!(
        station.command(Command::SetWalkProgram(gait())).expect("reply"),
        Reply::Ack { .. }
    ));
    // Keep the walk alive with zero corrections, as the station core does, and measure the frame rate.
    let started = Instant::now();
    let first = station.statistics().health.frames_received;
    let mut sequence = 0;
    while started.elapsed() < Duration::from_secs(2) {
        sequence += 1;
        let correction = StationDatagram::Correction {
            sequence,
            correction: HipCorrection::default(),
            valid_for_ms: 150,
        };
        station.send_datagram(&correction).expect("correction sent");
        std::thread::sleep(Duration::from_millis(50));
    }
    let statistics = station.statistics();
    let rate = (statistics.health.frames_received - first) as f64 / started.elapsed().as_secs_f64();
    assert!(
        (70.0..=90.0).contains(&rate),
        "frame rate {rate:.1} Hz, expected about 83"
    );
    assert!(statistics.health.frame_rate_hz > 60.0, "{statistics:?}");
    let frame = station.latest_frame().expect("frames");
    assert_eq!(frame.agent.arm, ArmState::Armed);
    assert_eq!(frame.agent.program, ProgramKind::Gait);
    let round_trip = statistics.health.round_trip.expect("heartbeat echoes");
    assert!(round_trip.p99 < Duration::from_millis(100), "{round_trip:?}");
    assert!(statistics.health.robot_clock_offset_ns.is_some());
    assert_eq!(statistics.drops.total(), 0, "{:?}", statistics.drops);

    // The command identifiers the link assigns increase, so nothing is refused as a replay.
    assert!(matches!(
        station
            .command(Command::SetWalkProgram(WalkProgram::Stand))
            .expect("reply"),
        Reply::Ack { .. }
    ));
    assert!(wait_until(Duration::from_secs(1), || station
        .latest_frame()
        .is_some_and(|frame| frame.agent.program == ProgramKind::Stand)));
}
