//! Hold the start pose and measure how still the torso stands: the experiment behind
//! docs/experiments/standing-still.md.
//!
//! `cargo run -p sim --release --example stand_still -- [SECONDS] [SEEDS] [SLOPES...]`, e.g.
//! `... -- 30 3 0 5 -5`. It stands the robot with `sim::stand_actuation()` (what `sim lola` holds when no
//! client commands it) under the default noise and disturbances, as `sim lola` does, and prints per slope
//! and seed the true torso pitch's mean, standard deviation and range, the IMU pitch angle's standard
//! deviation, whether and when it fell, and the centre of mass's position along the course relative to the
//! soles (how far inside the support polygon it stands). Environment overrides, to find the cause:
//! `SIM_K`, `SIM_D`, `SIM_TAU` (servo N·m/rad, N·m·s/rad, N·m), `SIM_FRICTION`, `SIM_STEP_US` (physics
//! step, µs), `SIM_QUIET=1` (no pushes, actuation noise or backlash), `SIM_PUSH` (N·s), `SIM_NOPUSH=1`
//! (pushes off, actuation noise and backlash on), `SIM_ACTUATION_NOISE`, `SIM_BACKLASH` (rad),
//! `SIM_NONOISE=1` (perfect sensors), `SIM_TRACE=1` (pitch every 0.5 s), `SIM_POSE=walk` (hold the walk
//! engine's stance instead), `SIM_ANKLE_DELTA`, `SIM_HIP_DELTA`, `SIM_KNEE_DELTA` (rad, added to the held
//! pose), `SIM_LEVEL=GAIN` (level the torso from the IMU through the ankles) and `SIM_IMPULSE=J` (one push
//! of J N·s along x instead of the runs, reporting the response).

use std::time::{Duration, Instant};

use sim::{Course, DisturbanceConfig, NoiseConfig, SimConfig, Simulation};

/// Mean, standard deviation, minimum and maximum of a series.
fn statistics(values: &[f64]) -> (f64, f64, f64, f64) {
    let n = values.len().max(1) as f64;
    let mean = values.iter().sum::<f64>() / n;
    let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    let low = values.iter().copied().fold(f64::INFINITY, f64::min);
    let high = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    (mean, variance.sqrt(), low, high)
}

fn config_for(degrees: f64, seed: u64) -> SimConfig {
    let read = |name: &str| std::env::var(name).ok().and_then(|v| v.parse::<f64>().ok());
    let flag = |name: &str| std::env::var(name).is_ok_and(|v| v == "1");
    let mut config = SimConfig {
        course: Course::slope(degrees),
        seed,
        ..SimConfig::default()
    };
    if flag("SIM_QUIET") {
        config.disturbances = DisturbanceConfig::none();
    }
    if flag("SIM_NOPUSH") {
        config.disturbances.push_rate = 0.0;
    }
    if flag("SIM_NONOISE") {
        config.noise = NoiseConfig::none();
    }
    if let Some(value) = read("SIM_PUSH") {
        config.disturbances.push_impulse = value;
    }
    if let Some(value) = read("SIM_ACTUATION_NOISE") {
        config.disturbances.actuation_noise = value;
    }
    if let Some(value) = read("SIM_BACKLASH") {
        config.disturbances.backlash = value;
    }
    if let Some(value) = read("SIM_K") {
        config.servo.stiffness = value;
    }
    if let Some(value) = read("SIM_D") {
        config.servo.damping = value;
    }
    if let Some(value) = read("SIM_TAU") {
        config.servo.torque_limit = value;
    }
    if let Some(value) = read("SIM_FRICTION") {
        config.friction = value;
    }
    if let Some(value) = read("SIM_STEP_US") {
        config.timestep = Duration::from_micros(value as u64);
    }
    config
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arguments: Vec<String> = std::env::args().collect();
    let seconds: f64 = arguments.get(1).map_or(Ok(30.0), |a| a.parse())?;
    let seeds: u64 = arguments.get(2).map_or(Ok(1), |a| a.parse())?;
    let slopes: Vec<f64> = if arguments.len() > 3 {
        arguments[3..]
            .iter()
            .map(|a| a.parse())
            .collect::<Result<_, _>>()?
    } else {
        vec![0.0, 5.0, -5.0]
    };
    let trace = std::env::var("SIM_TRACE").is_ok();
    if let Some(impulse) = std::env::var("SIM_IMPULSE")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
    {
        return impulse_response(impulse, &slopes);
    }
    let mut stand = sim::stand_actuation();
    // SIM_ANKLE_DELTA / SIM_HIP_DELTA / SIM_KNEE_DELTA (rad) change the held pose on both legs.
    let read = |name: &str| std::env::var(name).ok().and_then(|v| v.parse::<f32>().ok());
    // SIM_POSE=walk holds the walk engine's stance (what the executor stands in) instead of the start pose.
    if std::env::var("SIM_POSE").is_ok_and(|v| v == "walk") {
        stand.position.legs = control::walk::WalkEngine::stand_pose().map(|v| v as f32);
    }
    for leg in [&mut stand.position.legs.left, &mut stand.position.legs.right] {
        leg.ankle_pitch += read("SIM_ANKLE_DELTA").unwrap_or(0.0);
        leg.hip_pitch += read("SIM_HIP_DELTA").unwrap_or(0.0);
        leg.knee_pitch += read("SIM_KNEE_DELTA").unwrap_or(0.0);
    }
    let cycles = (seconds / 0.012).round() as usize;
    for &degrees in &slopes {
        for seed in 0..seeds {
            let mut simulation = Simulation::new(config_for(degrees, seed))?;
            let start = Instant::now();
            let (mut pitch, mut imu_pitch) = (Vec::new(), Vec::new());
            let mut fell_at = None;
            let mut margin = Vec::new();
            // SIM_LEVEL=GAIN (1/s): level the torso from the IMU's pitch angle (a sensor, not the truth)
            // by an integrating ankle pitch offset on both feet, limited to ±0.3 rad.
            let level = read("SIM_LEVEL").unwrap_or(0.0);
            let (mut offset, mut command, mut imu) = (0.0_f32, stand, 0.0_f32);
            for cycle in 0..cycles {
                if level > 0.0 {
                    offset = (offset + level * 0.012 * imu).clamp(-0.3, 0.3);
                    command = stand;
                    command.position.legs.left.ankle_pitch += offset;
                    command.position.legs.right.ankle_pitch += offset;
                }
                let sensors = simulation.step(&command);
                imu = sensors.imu.angles.pitch;
                let truth = simulation.ground_truth();
                if truth.fallen && fell_at.is_none() {
                    fell_at = Some(truth.time.as_secs_f64());
                }
                if fell_at.is_none() {
                    pitch.push(truth.torso.pitch);
                    imu_pitch.push(f64::from(sensors.imu.angles.pitch));
                    margin.push(simulation.centre_of_mass_over_soles());
                }
                if trace && cycle % 42 == 0 {
                    println!(
                        "  t {:5.2} pitch {:+.4} imu {:+.4} com−soles {:+.4} m pushes {} fallen {}",
                        truth.time.as_secs_f64(),
                        truth.torso.pitch,
                        sensors.imu.angles.pitch,
                        simulation.centre_of_mass_over_soles(),
                        truth.pushes,
                        truth.fallen
                    );
                }
            }
            let elapsed = start.elapsed().as_secs_f64();
            let (mean, std, low, high) = statistics(&pitch);
            let (_, imu_std, _, _) = statistics(&imu_pitch);
            let (com, _, com_low, com_high) = statistics(&margin);
            println!(
                "slope {degrees:+4.1}° seed {seed}: pitch mean {mean:+.4} std {std:.4} range [{low:+.4}, {high:+.4}] rad | IMU std {imu_std:.4} | CoM − sole centre along slope {com:+.4} [{com_low:+.4}, {com_high:+.4}] m | fell {} | {:.0}× real time",
                fell_at.map_or("no".to_string(), |t| format!("at {t:.2} s")),
                seconds / elapsed
            );
        }
    }
    Ok(())
}

/// `SIM_IMPULSE=J`: stand 2 s, push the torso with J N·s along x (negative = backwards) in one physics
/// step, and report the torso pitch's peak excursion from rest, how long it takes to come back within
/// 0.002 rad of rest, and how often it crosses rest on the way (ringing). Uses the same overrides.
fn impulse_response(impulse: f64, slopes: &[f64]) -> Result<(), Box<dyn std::error::Error>> {
    let stand = sim::stand_actuation();
    for &degrees in slopes {
        let mut simulation = Simulation::new(config_for(degrees, 0))?;
        for _ in 0..167 {
            simulation.step(&stand);
        }
        let rest = simulation.ground_truth().torso.pitch;
        simulation.push([impulse, 0.0, 0.0]);
        let (mut peak, mut settled, mut crossings, mut last_sign) = (0.0_f64, None, 0, 0.0_f64);
        let mut fallen = false;
        for cycle in 0..250 {
            simulation.step(&stand);
            let truth = simulation.ground_truth();
            fallen |= truth.fallen;
            let deviation = truth.torso.pitch - rest;
            if deviation.abs() > peak.abs() {
                peak = deviation;
            }
            if deviation.abs() > 0.0005 {
                if last_sign != 0.0 && deviation.signum() != last_sign {
                    crossings += 1;
                }
                last_sign = deviation.signum();
            }
            if deviation.abs() > 0.002 {
                settled = None;
            } else if settled.is_none() {
                settled = Some(f64::from(cycle + 1) * 0.012);
            }
        }
        println!(
            "slope {degrees:+4.1}° impulse {impulse:+.2} N·s: rest pitch {rest:+.4}, peak excursion {peak:+.4} rad, back within 0.002 rad after {}, crossings {crossings}, fallen {fallen}",
            settled.map_or("never (3 s)".to_string(), |t| format!("{t:.2} s"))
        );
    }
    Ok(())
}
