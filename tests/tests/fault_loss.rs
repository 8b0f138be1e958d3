//! The link under random loss, through the seeded fault proxy against a real in-process agent.
//!
//! - 20 % loss (plus jitter, duplication and reordering): no command is executed twice or out of order,
//!   and at least 99 % of the reliable commands complete within 1 s.
//! - 30 % loss (plus 10 % corruption): nothing unsafe is accepted. Motion requests while disarmed, NaN
//!   parameters and NaN corrections are refused, every actuation that reaches the body is finite and
//!   within the joint limits, and the agent never walks, although every command got its answer (sent
//!   again, as an operator would, when the loss made it arrive after its expiry or lost the connection).

mod fault_support;

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use fault_support::{Rig, gait, name};
use link::{ControlState, LinkError};
use protocol::{
    ArmState, Command, HipCorrection, NackReason, ProgramKind, Reply, StationDatagram, WalkProgram,
};
use tests::fault_proxy::Faults;

/// The arm state a command leaves behind, when it is acknowledged.
fn expected_arm(command: &Command, before: ArmState) -> ArmState {
    match command {
        Command::Arm => ArmState::Armed,
        Command::Disarm => ArmState::Disarmed,
        Command::EmergencyStop => ArmState::EmergencyStopped,
        _ => before,
    }
}

fn percentile(sorted: &[Duration], fraction: f64) -> Duration {
    let index = ((sorted.len() as f64 - 1.0) * fraction).round() as usize;
    sorted.get(index).copied().unwrap_or_default()
}

#[test]
fn twenty_percent_loss_executes_every_command_once_in_order_and_99_percent_within_a_second() {
    let faults = Faults {
        loss: 0.2,
        delay: Duration::from_millis(1),
        jitter: Duration::from_millis(2),
        duplication: 0.05,
        reordering: 0.05,
        reorder_delay: Duration::from_millis(15),
        corruption: 0.0,
    };
    // A generous station-side timeout, so that a slow command is measured rather than abandoned.
    let rig = Rig::start(faults, 20, Duration::from_secs(5));
    assert_eq!(
        rig.station.wait_for_handshake(Duration::from_secs(15)),
        ControlState::Allowed
    );
    // Any duplicated or reordered command would break this cycle: a repeated EmergencyStop after Disarm
    // latches the next Arm's refusal, an Arm overtaking EmergencyStop would be refused, and the agent
    // refuses any identifier that is not larger than the last (counted as refused).
    let script = [
        Command::Arm,
        Command::SetWalkProgram(WalkProgram::Stand),
        Command::EmergencyStop,
        Command::Disarm,
    ];
    let mut latencies = Vec::new();
    let mut arm = ArmState::Disarmed;
    let mut last_id = 0;
    for round in 0..30 {
        for command in &script {
            let started = Instant::now();
            let reply = rig.station.command(command.clone());
            latencies.push(started.elapsed());
            let id = match reply {
                Ok(Reply::Ack { id }) => id,
                other => panic!("round {round}: {} got {other:?}", name(command)),
            };
            assert!(
                id > last_id,
                "reply identifiers must increase: {id} after {last_id}"
            );
            last_id = id;
            arm = expected_arm(command, arm);
            // The executor runs the command before it replies, so its state is already visible.
            let state = rig.agent.state();
            assert_eq!(state.arm, arm, "round {round}: after {}", name(command));
        }
    }
    let statistics = rig.agent.statistics();
    assert_eq!(statistics.executor.refused_commands, 0, "{statistics:?}");
    let counts = rig.proxy.counts();
    let lost = counts.to_agent.lost + counts.to_station.lost;
    let received = counts.to_agent.received + counts.to_station.received;
    let loss = lost as f64 / received as f64;
    assert!((0.15..0.25).contains(&loss), "proxy loss {loss:.3}: {counts:?}");
    assert!(
        counts.to_agent.duplicated > 0 && counts.to_agent.reordered > 0,
        "{counts:?}"
    );

    latencies.sort();
    let slow = latencies
        .iter()
        .filter(|latency| **latency > Duration::from_secs(1))
        .count();
    eprintln!(
        "20 % loss: {} commands, p50 {:?}, p99 {:?}, max {:?}, {slow} over 1 s, proxy {counts:?}",
        latencies.len(),
        percentile(&latencies, 0.5),
        percentile(&latencies, 0.99),
        latencies.last()
    );
    assert!(
        slow * 100 <= latencies.len(),
        "{slow} of {} commands took over 1 s",
        latencies.len()
    );
    let health = rig.station.statistics().health;
    eprintln!(
        "20 % loss: station sees {:.1} frames/s, frame loss {:.1} %, round trip {:?}",
        health.frame_rate_hz, health.frame_loss_percent, health.round_trip
    );
    let body = rig.body_log();
    assert_eq!((body.non_finite, body.out_of_limits), (0, 0), "{body:?}");
}

#[test]
fn thirty_percent_loss_with_corruption_accepts_nothing_unsafe() {
    let faults = Faults {
        loss: 0.3,
        delay: Duration::from_millis(1),
        jitter: Duration::from_millis(3),
        duplication: 0.05,
        reordering: 0.1,
        reorder_delay: Duration::from_millis(15),
        corruption: 0.1,
    };
    let rig = Rig::start(faults, 30, Duration::from_secs(8));
    assert_eq!(
        rig.station.wait_for_handshake(Duration::from_secs(20)),
        ControlState::Allowed
    );
    // Watch the agent's state throughout, from another thread: it must never start walking.
    let walked = AtomicBool::new(false);
    let stop = AtomicBool::new(false);
    std::thread::scope(|scope| {
        scope.spawn(|| {
            while !stop.load(Ordering::Relaxed) {
                if matches!(
                    rig.agent.state().program,
                    ProgramKind::Gait | ProgramKind::Playback
                ) {
                    walked.store(true, Ordering::Relaxed);
                }
                std::thread::sleep(Duration::from_millis(1));
            }
        });
        let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run_script(&rig)));
        stop.store(true, Ordering::Relaxed);
        if let Err(panic) = result {
            std::panic::resume_unwind(panic);
        }
    });
    assert!(!walked.load(Ordering::Relaxed), "the agent walked");
    let state = rig.agent.state();
    assert_eq!(state.arm, ArmState::Disarmed);
    assert!(
        matches!(state.program, ProgramKind::Stand | ProgramKind::Relaxed),
        "{state:?}"
    );
    let statistics = rig.agent.statistics();
    assert!(statistics.executor.rejected_corrections > 0, "{statistics:?}");
    let counts = rig.proxy.counts();
    assert!(
        counts.to_agent.corrupted > 0 && counts.to_station.corrupted > 0,
        "{counts:?}"
    );
    let body = rig.body_log();
    assert!(body.writes > 100, "{body:?}");
    assert_eq!((body.non_finite, body.out_of_limits), (0, 0), "{body:?}");
    eprintln!("30 % loss: agent {statistics:?}, proxy {counts:?}");
}

/// How often the 30 % loss script sends a command whose answer the loss made late or lost.
const COMMAND_ATTEMPTS: usize = 5;

/// Commands that must be refused, interleaved with ones that must be accepted, and bad corrections.
// A test helper outside `#[test]`, which clippy cannot tell from production code: failing loudly is its job.
#[allow(clippy::panic)]
fn run_script(rig: &Rig) {
    // Under 30 % loss a command can be delivered after its expiry (the stream's retransmissions back
    // off) or lose its connection; the agent refuses the late one, and an operator sends it again. Either
    // way nothing ran, so the script retries those, a few times, and checks every other answer.
    let command = |command: Command| {
        let label = name(&command);
        let mut last = String::new();
        for _attempt in 0..COMMAND_ATTEMPTS {
            match rig.station.command(command.clone()) {
                Ok(Reply::Nack {
                    reason: reason @ NackReason::Expired { .. },
                    ..
                }) => last = reason.to_string(),
                Ok(reply) => return reply,
                Err(error @ (LinkError::Timeout { .. } | LinkError::NotConnected)) => {
                    last = error.to_string();
                    std::thread::sleep(Duration::from_millis(200));
                }
                Err(error) => panic!("{label}: no reply under 30 % loss: {error}"),
            }
        }
        panic!("{label}: no answer in {COMMAND_ATTEMPTS} attempts under 30 % loss, the last: {last}")
    };
    let nack = |reply: Reply| match reply {
        Reply::Nack { reason, .. } => reason,
        Reply::Ack { id } => panic!("command {id} was accepted but must be refused"),
    };

    assert_eq!(
        nack(command(Command::SetWalkProgram(gait()))),
        NackReason::NotArmed
    );
    assert!(matches!(command(Command::Arm), Reply::Ack { .. }));
    let mut bad_gait = gait();
    if let WalkProgram::Gait { parameters, .. } = &mut bad_gait {
        parameters.step_height = f64::NAN;
    }
    assert!(matches!(
        nack(command(Command::SetWalkProgram(bad_gait))),
        NackReason::Invalid(_)
    ));
    // NaN and absurd corrections, sent repeatedly so that some get through the loss.
    for sequence in 1..=60u64 {
        let value = if sequence % 2 == 0 { f32::NAN } else { 50.0 };
        let correction = StationDatagram::Correction {
            sequence,
            correction: HipCorrection {
                left_roll: value,
                left_pitch: value,
                right_roll: -value,
                right_pitch: value,
            },
            valid_for_ms: 200,
        };
        let _ = rig.station.send_datagram(&correction);
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(matches!(command(Command::EmergencyStop), Reply::Ack { .. }));
    assert_eq!(
        nack(command(Command::SetWalkProgram(gait()))),
        NackReason::EmergencyStopLatched
    );
    assert_eq!(nack(command(Command::Arm)), NackReason::EmergencyStopLatched);
    assert!(matches!(command(Command::Disarm), Reply::Ack { .. }));
    assert_eq!(
        nack(command(Command::SetWalkProgram(gait()))),
        NackReason::NotArmed
    );
}
