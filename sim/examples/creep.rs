//! Does the standing robot turn on its soles? Hold the start pose at full stiffness and measure the true
//! yaw of the torso and of both feet, and the yaw the leg joints' forward kinematics give the torso over
//! its feet: a robot that turns while its legs do not has its soles creeping on the ground. The experiment
//! behind docs/sim.md, "Contact" (the creep), and the robot's gyroscope bias learned while standing
//! (docs/gait.md, "Steering").
//!
//! `cargo run -p sim --release --example creep -- [SECONDS] [SEEDS...]`, e.g. `... -- 12 1 500 505`.
//! Calm settings (the steering targets' own): default sensor noise, actuation noise and backlash, no pushes.
//! Per seed it prints, from 2.5 s on (the start pose settles first): the torso's true yaw drift
//! over the run and its largest excursion, the worst mean yaw rate over any 2.5 s window (what a bias
//! learned over that window takes in), the feet's own yaw drift and the joints' yaw drift. Environment
//! overrides, to find the cause: `SIM_QUIET=1` (no actuation noise or backlash), `SIM_ACTUATION_NOISE`,
//! `SIM_BACKLASH` (rad), `SIM_NONOISE=1` (perfect sensors), `SIM_FRICTION`, `SIM_STEP_US` (physics step,
//! µs), `SIM_ITERATIONS` (solver substeps), `SIM_SLOPE` (degrees), `SIM_TRACE=1` (every 0.5 s), `SIM_STICTION=0` (the soles' grip off,
//! [`sim::stiction`]: the creep as it was).

use std::time::{Duration, Instant};

use control::gait::NAO_LEG;
use control::gait::coupled::forward_with_hip;
use protocol::{Joints, Side};
use sim::{Course, DisturbanceConfig, NoiseConfig, SimConfig, Simulation};

/// The window over which the steering tests' stand learns the gyroscope bias, cycles (2.5 s).
const WINDOW: usize = 208;
/// Cycles left out at the start while the robot settles on its soles (2.5 s: the start pose's sag
/// turns the torso by about 0.1° in the first two seconds, with or without the soles' grip).
const SETTLE: usize = 208;

fn config_for(seed: u64) -> SimConfig {
    let read = |name: &str| std::env::var(name).ok().and_then(|v| v.parse::<f64>().ok());
    let flag = |name: &str| std::env::var(name).is_ok_and(|v| v == "1");
    let mut config = SimConfig {
        course: Course::slope(read("SIM_SLOPE").unwrap_or(0.0)),
        seed,
        disturbances: DisturbanceConfig {
            push_rate: 0.0,
            ..DisturbanceConfig::default()
        },
        ..SimConfig::default()
    };
    if flag("SIM_QUIET") {
        config.disturbances = DisturbanceConfig::none();
    }
    if flag("SIM_NONOISE") {
        config.noise = NoiseConfig::none();
    }
    if let Some(value) = read("SIM_ACTUATION_NOISE") {
        config.disturbances.actuation_noise = value;
    }
    if let Some(value) = read("SIM_BACKLASH") {
        config.disturbances.backlash = value;
    }
    if let Some(value) = read("SIM_FRICTION") {
        config.friction = value;
    }
    if let Some(value) = read("SIM_STEP_US") {
        config.timestep = Duration::from_micros(value as u64);
    }
    if let Some(value) = read("SIM_ITERATIONS") {
        config.solver_iterations = value as u32;
    }
    if std::env::var("SIM_STICTION").is_ok_and(|v| v == "0") {
        config.stiction = false;
    }
    config
}

/// The torso's yaw over its feet from the measured leg joints, rad (as `robot::heading::stance_yaw`).
fn joint_yaw(position: &Joints<f32>) -> f64 {
    let legs = position.legs.map(f64::from);
    let hip = f64::from(position.hip_yaw_pitch);
    let left = forward_with_hip(&NAO_LEG, Side::Left, hip, &legs.left).yaw;
    let right = forward_with_hip(&NAO_LEG, Side::Right, hip, &legs.right).yaw;
    -(left + right) / 2.0
}

/// Change of `series` from its first value to its last, and its largest excursion from the first.
fn drift_and_excursion(series: &[f64]) -> (f64, f64) {
    let first = series.first().copied().unwrap_or(0.0);
    let last = series.last().copied().unwrap_or(0.0);
    let excursion = series.iter().map(|v| (v - first).abs()).fold(0.0, f64::max);
    (last - first, excursion)
}

/// The largest |mean rate| over any window of [`WINDOW`] cycles, rad/s.
fn worst_window_rate(series: &[f64], cycle: f64) -> f64 {
    series
        .windows(WINDOW)
        .map(|w| ((w[WINDOW - 1] - w[0]) / (cycle * (WINDOW - 1) as f64)).abs())
        .fold(0.0, f64::max)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arguments: Vec<String> = std::env::args().collect();
    let seconds: f64 = arguments.get(1).map_or(Ok(12.0), |a| a.parse())?;
    let seeds: Vec<u64> = if arguments.len() > 2 {
        arguments[2..]
            .iter()
            .map(|a| a.parse())
            .collect::<Result<_, _>>()?
    } else {
        vec![1]
    };
    let cycle = sim::CYCLE.as_secs_f64();
    let cycles = (seconds / cycle).round() as usize;
    let stand = sim::stand_actuation();
    let mut worst = 0.0_f64;
    let started = Instant::now();
    for seed in seeds {
        let mut simulation = Simulation::new(config_for(seed))?;
        let (mut torso, mut feet, mut joints) = (Vec::new(), Vec::new(), Vec::new());
        for index in 0..cycles {
            let sensors = simulation.step(&stand);
            if index < SETTLE {
                continue;
            }
            let truth = simulation.ground_truth();
            torso.push(truth.torso.yaw);
            let [left, right] = simulation.foot_poses();
            feet.push((left.yaw + right.yaw) / 2.0);
            joints.push(joint_yaw(&sensors.position));
            if std::env::var("SIM_TRACE").is_ok_and(|v| v == "1") && index % 42 == 0 {
                println!(
                    "  {:.1} s: torso yaw {:+.4}°, feet {:+.4}°, joints {:+.4}°, pitch {:+.4}°, roll {:+.4}°",
                    index as f64 * cycle,
                    truth.torso.yaw.to_degrees(),
                    ((left.yaw + right.yaw) / 2.0).to_degrees(),
                    joint_yaw(&sensors.position).to_degrees(),
                    truth.torso.pitch.to_degrees(),
                    truth.torso.roll.to_degrees()
                );
            }
        }
        let (torso_drift, torso_excursion) = drift_and_excursion(&torso);
        let (feet_drift, _) = drift_and_excursion(&feet);
        let (joint_drift, _) = drift_and_excursion(&joints);
        let window_rate = worst_window_rate(&torso, cycle);
        worst = worst.max(window_rate);
        println!(
            "seed {seed}: torso yaw drift {:+.3}° (largest excursion {:.3}°), worst 2.5 s mean rate {window_rate:.5} rad/s; feet yaw drift {:+.3}°, joints' yaw drift {:+.3}°; fell {}",
            torso_drift.to_degrees(),
            torso_excursion.to_degrees(),
            feet_drift.to_degrees(),
            joint_drift.to_degrees(),
            simulation.ground_truth().fallen
        );
    }
    println!(
        "worst 2.5 s mean yaw rate over all seeds: {worst:.5} rad/s ({:.2}°/min); {:.1} s of CPU",
        worst.to_degrees() * 60.0,
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
