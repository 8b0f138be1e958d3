//! `Station::step`, the pure core every mode runs once per 12 ms cycle, with the shipped configuration:
//! the gait database, and the shipped TDSM model classifying at every phase boundary of a 12.8 s walk
//! (32 phases), while the station sends keep-alive corrections. Criterion gives the mean; a separate pass
//! times 100,000 single steps and prints p50, p99 and the maximum, since the target is about the tail.
//! The same step with the robot's IMU calibration taken out before recognition runs beside it.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::time::{Duration, Instant};

use control::imu_calibration::ImuCalibration;
use control::station::{OperatorEvent, Station, StepOutput, Tick};
use criterion::{Criterion, criterion_group, criterion_main};
use protocol::{ArmState, GaitTag, ProgramKind, SensorFrame, WalkPhase};
use station::setup::{GaitTiming, WalkChoice, station_config_at};

const CYCLE: Duration = Duration::from_millis(12);
const PERIOD_NS: u64 = 12_800_000_000;
const PHASES: u16 = 32;

/// The frame of cycle `n` of a walk at the paper's timing, with a gently swaying IMU.
fn frame(n: u64) -> SensorFrame {
    let time_ns = n * 12_000_000;
    let within = time_ns % PERIOD_NS;
    let fraction_of_period = within as f64 / PERIOD_NS as f64;
    let phase_position = fraction_of_period * f64::from(PHASES);
    let mut frame = SensorFrame {
        sequence: n,
        robot_time_ns: time_ns,
        phase: Some(WalkPhase {
            cycle: time_ns / PERIOD_NS,
            index: phase_position.floor() as u16,
            phase_count: PHASES,
            fraction: phase_position.fract() as f32,
        }),
        ..SensorFrame::default()
    };
    let sway = (fraction_of_period * std::f64::consts::TAU).sin() as f32;
    frame.imu.angles.roll = 0.03 * sway;
    frame.imu.angles.pitch = -0.02 + 0.01 * sway;
    frame.imu.gyroscope.x = 0.1 * sway;
    frame.imu.accelerometer.z = -9.81;
    frame.imu.accelerometer.x = 0.2 * sway;
    frame.agent.arm = ArmState::Armed;
    frame.agent.program = ProgramKind::Gait;
    frame.agent.gait = GaitTag::Flat;
    frame
}

/// The station walking the paper-timing gaits (whose model classifies these frames), with or without an
/// IMU calibration.
fn walking_station(imu: Option<ImuCalibration>) -> (Station, StepOutput) {
    let mut config = station_config_at(&WalkChoice::Gait, GaitTiming::Paper).unwrap();
    config.imu_calibration = imu;
    let mut station = Station::new(config);
    let mut output = StepOutput::default();
    let events = [OperatorEvent::Arm, OperatorEvent::Walk];
    let tick = Tick {
        time: Duration::ZERO,
        sensors: None,
        demonstration: None,
        events: &events,
    };
    station.step(&tick, &mut output);
    (station, output)
}

/// Step `n` of the walk (building the frame is a copy of a small struct, well under the step's cost).
fn step_at(station: &mut Station, output: &mut StepOutput, n: u64) {
    let frame = frame(n);
    let tick = Tick {
        time: CYCLE * u32::try_from(n).unwrap_or(u32::MAX),
        sensors: Some(&frame),
        demonstration: None,
        events: &[],
    };
    station.step(&tick, output);
}

/// An IMU calibration of the size a robot has.
fn calibration() -> ImuCalibration {
    let mut imu = ImuCalibration::default();
    imu.accelerometer_offset.x = 0.15;
    imu.accelerometer_offset.y = -0.1;
    imu.angle_offset.pitch = 0.01;
    imu
}

fn step(criterion: &mut Criterion) {
    for (name, imu) in [
        ("station_step_walking_with_tdsm", None),
        (
            "station_step_walking_with_tdsm_imu_calibrated",
            Some(calibration()),
        ),
    ] {
        let (mut station, mut output) = walking_station(imu);
        let mut n = 1_u64;
        criterion.bench_function(name, |bencher| {
            bencher.iter(|| {
                step_at(&mut station, &mut output, n);
                n += 1;
            });
        });
    }

    // The tail: time each of 100,000 steps (20 minutes of robot time, 3,000 phase boundaries).
    let (mut station, mut output) = walking_station(None);
    let mut samples = Vec::with_capacity(100_000);
    let (mut classified, mut walking) = (0_u32, true);
    for n in 1..=100_000_u64 {
        let started = Instant::now();
        step_at(&mut station, &mut output, n);
        samples.push(started.elapsed());
        classified += u32::from(output.telemetry.terrain.is_some());
        walking &= output.telemetry.walking;
    }
    // Otherwise the figure would be of an idle core.
    assert!(
        walking && classified > 2_500,
        "walking {walking}, {classified} classifications"
    );
    samples.sort_unstable();
    let at = |quantile: f64| samples[((samples.len() - 1) as f64 * quantile) as usize];
    println!(
        "station_step over 100,000 steps ({classified} phase classifications): p50 {:?}, p99 {:?}, p99.9 {:?}, max {:?}",
        at(0.5),
        at(0.99),
        at(0.999),
        samples[samples.len() - 1]
    );
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(50).measurement_time(Duration::from_secs(5));
    targets = step
}
criterion_main!(benches);
