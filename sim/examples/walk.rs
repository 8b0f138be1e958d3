//! Walk the simulated NAO open-loop with `control::walk` and report distance, falls and heading drift.
//!
//! `cargo run -p sim --release --example walk -- [COURSE] [SECONDS] [RUNS] [quiet]`
//! e.g. `... -- uphill:5 60 5` (default disturbances) or `... -- flat 30 1 quiet` (no pushes or noise).

use std::time::Duration;

use control::walk::WalkEngine;
use sim::{Course, DisturbanceConfig, SimConfig, Simulation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arguments: Vec<String> = std::env::args().collect();
    let course = Course::parse(arguments.get(1).map_or("flat", String::as_str))?;
    let seconds: f64 = arguments.get(2).map_or(Ok(30.0), |a| a.parse())?;
    let runs: u64 = arguments.get(3).map_or(Ok(1), |a| a.parse())?;
    let quiet = arguments.get(4).is_some_and(|a| a == "quiet");
    let mut falls = 0;
    for seed in 0..runs {
        let mut config = SimConfig {
            course: course.clone(),
            seed,
            disturbances: if quiet {
                DisturbanceConfig::none()
            } else {
                DisturbanceConfig::default()
            },
            ..SimConfig::default()
        };
        // Overrides for tuning runs: SIM_FRICTION, SIM_PUSH (N·s), SIM_ACTUATION_NOISE (rad), SIM_BACKLASH (rad).
        let read = |name: &str| std::env::var(name).ok().and_then(|v| v.parse::<f64>().ok());
        if let Some(value) = read("SIM_FRICTION") {
            config.friction = value;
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
        // The heading assist experiment (docs/sim.md, "Heading"), off by default: SIM_HEADING_ASSIST=1
        // turns it on with its old gains, SIM_HEADING_K (N·m/rad), SIM_HEADING_D (N·m·s/rad) and
        // SIM_HEADING_LIMIT (N·m) change them. Any run with it on says so in its output.
        if std::env::var("SIM_HEADING_ASSIST").is_ok_and(|value| value == "1") {
            config.heading_assist = sim::HeadingAssist::experiment();
        }
        if let Some(value) = read("SIM_HEADING_K") {
            config.heading_assist.stiffness = value;
        }
        if let Some(value) = read("SIM_HEADING_D") {
            config.heading_assist.damping = value;
        }
        if let Some(value) = read("SIM_HEADING_LIMIT") {
            config.heading_assist.torque_limit = value;
        }
        if let Some(line) = config.heading_assist.describe() {
            println!("{line}");
        }
        let mut simulation = Simulation::new(config)?;
        let mut engine = WalkEngine::new();
        engine.set_program(control::gait::default_flat_program())?;
        let mut command = sim::stand_actuation();
        let cycles = (seconds / 0.012) as usize;
        let trace = std::env::var("SIM_TRACE").is_ok();
        for cycle in 0..cycles {
            if trace && cycle % 83 == 0 {
                let t = simulation.ground_truth();
                println!(
                    "  t {:5.1} x {:+.3} y {:+.3} yaw {:+6.1}° pitch {:+5.1}° roll {:+5.1}°",
                    t.time.as_secs_f64(),
                    t.torso.position[0],
                    t.torso.position[1],
                    t.torso.yaw.to_degrees(),
                    t.torso.pitch.to_degrees(),
                    t.torso.roll.to_degrees()
                );
            }
            let output = engine.step(Duration::from_millis(12));
            command.position.legs = output.legs.map(|v| v as f32);
            command.position.hip_yaw_pitch = output.hip_yaw_pitch as f32;
            simulation.step(&command);
            if simulation.ground_truth().fallen {
                break;
            }
        }
        let truth = simulation.ground_truth();
        falls += u32::from(truth.fallen);
        println!(
            "seed {seed}: {:.2} m in {:.1} s, fallen {}, yaw {:+.1}°, y {:+.2} m, pushes {}",
            truth.distance,
            truth.time.as_secs_f64(),
            truth.fallen,
            truth.torso.yaw.to_degrees(),
            truth.torso.position[1],
            truth.pushes
        );
    }
    println!("{course}: {falls}/{runs} runs fell within {seconds} s");
    Ok(())
}
