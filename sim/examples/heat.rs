//! How the simulated motors heat and the battery drains: stand for a while, then walk open-loop (no pushes,
//! no noise), and print every 60 s the hottest joint, its temperature and status, the mean squared current
//! of the hottest leg joints, and the battery charge. The figures behind the thermal model's constants in
//! docs/sim.md ("Heat and battery").
//!
//! `cargo run -p sim --release --example heat -- [STAND_SECONDS] [WALK_SECONDS]` (defaults 600 and 1800).

use std::time::Duration;

use control::walk::WalkEngine;
use protocol::JointId;
use sim::{DisturbanceConfig, NoiseConfig, SimConfig, Simulation};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arguments: Vec<String> = std::env::args().collect();
    let stand_seconds: f64 = arguments.get(1).map_or(Ok(600.0), |a| a.parse())?;
    let walk_seconds: f64 = arguments.get(2).map_or(Ok(1800.0), |a| a.parse())?;
    let mut simulation = Simulation::new(SimConfig {
        noise: NoiseConfig::none(),
        disturbances: DisturbanceConfig::none(),
        ..SimConfig::default()
    })?;
    let mut engine = WalkEngine::new();
    let mut command = sim::stand_actuation();
    let cycles_standing = (stand_seconds / 0.012) as usize;
    let cycles = cycles_standing + (walk_seconds / 0.012) as usize;
    let watched = [JointId::LKneePitch, JointId::LAnklePitch, JointId::LHipPitch];
    let mut squared = [0.0f64; 3];
    let mut samples = 0u32;
    for cycle in 0..cycles {
        if cycle == cycles_standing {
            engine.set_program(control::gait::default_flat_program())?;
        }
        if cycle >= cycles_standing {
            let output = engine.step(Duration::from_millis(12));
            command.position.legs = output.legs.map(|v| v as f32);
            command.position.hip_yaw_pitch = output.hip_yaw_pitch as f32;
        }
        let sensors = simulation.step(&command);
        for (sum, joint) in squared.iter_mut().zip(watched) {
            *sum += f64::from(sensors.current.get(joint)).powi(2);
        }
        samples += 1;
        if (cycle + 1) % 5000 == 0 || cycle + 1 == cycles {
            let (hottest, celsius) = JointId::ALL
                .into_iter()
                .map(|joint| (joint, sensors.temperature.get(joint)))
                .fold((JointId::HeadYaw, f32::MIN), |best, next| {
                    if next.1 > best.1 { next } else { best }
                });
            let mean: Vec<String> = squared
                .iter()
                .zip(watched)
                .map(|(sum, joint)| format!("{} {:.2} A²", joint.name(), sum / f64::from(samples)))
                .collect();
            println!(
                "t {:6.0} s {}: hottest {} {celsius:.1} °C (status {}), mean I² {}; battery {:.1} %{}",
                simulation.ground_truth().time.as_secs_f64(),
                if cycle < cycles_standing {
                    "standing"
                } else {
                    "walking "
                },
                hottest.name(),
                sensors.status.get(hottest),
                mean.join(", "),
                100.0 * sensors.battery.charge,
                if simulation.ground_truth().fallen {
                    ", FALLEN"
                } else {
                    ""
                }
            );
            squared = [0.0; 3];
            samples = 0;
        }
    }
    Ok(())
}
