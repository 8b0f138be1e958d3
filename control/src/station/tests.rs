//! Tests of the station step.

use std::time::Duration;

use protocol::{
    ArmState, Command, GaitParameters, GaitTag, HipCorrection, SensorFrame, StationDatagram, WalkProgram,
    WatchdogState,
};

use super::*;

fn parameters(step_half_length: f64) -> GaitParameters {
    GaitParameters {
        step_half_length,
        step_height: 0.02,
        foot_lateral_offset: 0.05,
        waist_advance: 0.01,
        waist_sway: 0.03,
        half_period_samples: 50,
        sample_time: 0.01,
        hip_height: 0.19,
        torso_pitch: 0.0,
        ankle_pitch_offset: 0.0,
        phase_count: 32,
    }
}

fn station() -> Station {
    Station::new(StationConfig::new(GaitChoices {
        flat: parameters(0.01),
        uphill: parameters(0.02),
        downhill: parameters(0.03),
    }))
}

fn step(station: &mut Station, millis: u64, events: &[OperatorEvent]) -> StepOutput {
    let mut out = StepOutput::default();
    let tick = Tick {
        time: Duration::from_millis(millis),
        sensors: None,
        demonstration: None,
        events,
    };
    station.step(&tick, &mut out);
    out
}

#[test]
fn arm_then_walk_sends_the_flat_gait() {
    let mut station = station();
    let out = step(&mut station, 0, &[OperatorEvent::Arm, OperatorEvent::Walk]);
    assert_eq!(out.commands[0], Command::Arm);
    assert_eq!(
        out.commands[1],
        Command::SetWalkProgram(WalkProgram::Gait {
            tag: GaitTag::Flat,
            parameters: parameters(0.01)
        })
    );
    assert!(out.telemetry.walking);
}

#[test]
fn emergency_stop_ends_the_walk() {
    let mut station = station();
    step(&mut station, 0, &[OperatorEvent::Arm, OperatorEvent::Walk]);
    let out = step(&mut station, 10, &[OperatorEvent::EmergencyStop]);
    assert_eq!(out.commands, vec![Command::EmergencyStop]);
    assert!(!station.walking());
}

#[test]
fn heartbeats_at_ten_hertz_and_keep_alive_corrections_while_walking() {
    let mut station = station();
    let (mut heartbeats, mut corrections) = (0, 0);
    step(&mut station, 0, &[OperatorEvent::Walk]);
    for millis in (12..=1000).step_by(12) {
        for datagram in step(&mut station, millis, &[]).datagrams {
            match datagram {
                StationDatagram::Heartbeat { .. } => heartbeats += 1,
                StationDatagram::Correction {
                    correction,
                    valid_for_ms,
                    ..
                } => {
                    assert_eq!(correction, HipCorrection::default());
                    assert_eq!(valid_for_ms, 100);
                    corrections += 1;
                }
                StationDatagram::WalkVelocity { .. } => panic!("nobody steered, yet a walk request was sent"),
                StationDatagram::FootPlacement { .. } => {
                    panic!("nobody placed a foot, yet a foot placement was sent")
                }
            }
        }
    }
    assert!((9..=10).contains(&heartbeats), "{heartbeats} heartbeats in 1 s");
    assert!(corrections >= 40, "{corrections} corrections in 1 s");
}

#[test]
fn a_failsafe_on_the_agent_ends_the_walk_until_the_operator_walks_again() {
    let mut station = station();
    step(&mut station, 0, &[OperatorEvent::Arm, OperatorEvent::Walk]);
    let mut frame = SensorFrame::default();
    frame.agent.arm = ArmState::Armed;
    frame.agent.watchdog = WatchdogState::HoldingStand;
    let mut out = StepOutput::default();
    station.step(
        &Tick {
            time: Duration::from_millis(12),
            sensors: Some(&frame),
            demonstration: None,
            events: &[],
        },
        &mut out,
    );
    assert!(!out.telemetry.walking);
    frame.agent.watchdog = WatchdogState::Nominal;
    station.step(
        &Tick {
            time: Duration::from_millis(24),
            sensors: Some(&frame),
            demonstration: None,
            events: &[],
        },
        &mut out,
    );
    assert!(!out.telemetry.walking, "the walk must not resume by itself");
}

#[test]
fn forced_gait_wins_over_recognition_until_automatic() {
    let mut station = station();
    step(&mut station, 0, &[OperatorEvent::Walk]);
    let out = step(&mut station, 12, &[OperatorEvent::ForceGait(GaitTag::Uphill)]);
    assert_eq!(
        out.commands,
        vec![Command::SwitchGait {
            tag: GaitTag::Uphill,
            parameters: parameters(0.02)
        }]
    );
    let mut out = StepOutput::default();
    station.recognised_gait(GaitTag::Downhill, &mut out);
    assert!(out.commands.is_empty());
    step(&mut station, 24, &[OperatorEvent::AutomaticGait]);
    station.recognised_gait(GaitTag::Downhill, &mut out);
    assert_eq!(
        out.telemetry.gait_switch,
        Some((GaitTag::Downhill, SwitchCause::TerrainRecognised))
    );
}

#[test]
fn a_terrain_label_is_reported_until_cleared_and_decides_nothing() {
    let mut labelled = station();
    let mut unlabelled = station();
    let label = [OperatorEvent::LabelTerrain(Some(crate::tdsm::Terrain::Uphill))];
    let first = step(&mut labelled, 0, &label);
    let reference = step(&mut unlabelled, 0, &[]);
    assert_eq!(first.telemetry.terrain_label, Some(crate::tdsm::Terrain::Uphill));
    assert_eq!(first.commands, reference.commands);
    assert_eq!(first.datagrams, reference.datagrams);
    let later = step(&mut labelled, 100, &[]);
    assert_eq!(later.telemetry.terrain_label, Some(crate::tdsm::Terrain::Uphill));
    let cleared = step(&mut labelled, 200, &[OperatorEvent::LabelTerrain(None)]);
    assert_eq!(cleared.telemetry.terrain_label, None);
}

#[test]
fn a_steered_walk_sends_its_request_until_the_walk_ends_and_then_forgets_it() {
    let mut station = station();
    let turn = protocol::WalkVelocity {
        turn: 0.3,
        ..protocol::WalkVelocity::ZERO
    };
    step(
        &mut station,
        0,
        &[OperatorEvent::Walk, OperatorEvent::Steer(turn)],
    );
    let requests = |output: &StepOutput| {
        output
            .datagrams
            .iter()
            .filter_map(|datagram| match datagram {
                StationDatagram::WalkVelocity {
                    sequence,
                    velocity,
                    valid_for_ms,
                } => Some((*sequence, *velocity, *valid_for_ms)),
                _ => None,
            })
            .collect::<Vec<_>>()
    };
    let mut sequences = Vec::new();
    for millis in (12..=240).step_by(12) {
        let output = step(&mut station, millis, &[]);
        assert_eq!(output.telemetry.steer, Some(turn));
        for (sequence, velocity, valid_for_ms) in requests(&output) {
            assert_eq!((velocity, valid_for_ms), (turn, 100));
            sequences.push(sequence);
        }
    }
    // One request per 20 ms correction period, numbered upwards.
    assert!(
        sequences.len() >= 10 && sequences.windows(2).all(|pair| pair[1] > pair[0]),
        "{sequences:?}"
    );
    let stopped = step(&mut station, 252, &[OperatorEvent::Stand]);
    assert!(requests(&stopped).is_empty() && stopped.telemetry.steer.is_none());
    // The next walk cruises until the operator steers again.
    step(&mut station, 264, &[OperatorEvent::Walk]);
    for millis in (276..=500).step_by(12) {
        assert!(requests(&step(&mut station, millis, &[])).is_empty());
    }
}
