//! Standing signature on flat and ±4°/±5° (perfect sensors, no disturbances, 10 s, means of the last 5 s):
//! the table in docs/sim.md. `cargo run -p sim --release --example probe`.
use sim::{Course, DisturbanceConfig, NoiseConfig, SimConfig, Simulation};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    for degrees in [0.0, 5.0, -5.0, 4.0, -4.0] {
        let config = SimConfig {
            course: Course::slope(degrees),
            noise: NoiseConfig::none(),
            disturbances: DisturbanceConfig::none(),
            ..SimConfig::default()
        };
        let mut simulation = Simulation::new(config)?;
        let stand = sim::stand_actuation();
        let start = Instant::now();
        let cycles = 833;
        let (mut acc_x, mut ang_y, mut fsr) = (0.0, 0.0, 0.0);
        for cycle in 0..cycles {
            let sensors = simulation.step(&stand);
            if cycle == 0 || cycle == 1 || cycle == 10 {
                let t = simulation.ground_truth();
                println!(
                    "  cycle {cycle}: acc {:?} angles {:?} z {:.4} fsr {:.2}",
                    sensors.imu.accelerometer,
                    sensors.imu.angles,
                    t.torso.position[2],
                    sensors.fsr.left.total() + sensors.fsr.right.total()
                );
            }
            if cycle >= cycles / 2 {
                acc_x += f64::from(sensors.imu.accelerometer.x);
                ang_y += f64::from(sensors.imu.angles.pitch);
                fsr += f64::from(sensors.fsr.left.total() + sensors.fsr.right.total());
            }
        }
        let elapsed = start.elapsed().as_secs_f64();
        let n = f64::from(cycles / 2 + cycles % 2);
        let truth = simulation.ground_truth();
        println!("  fsr L {:?}", simulation.step(&stand).fsr.left);
        println!(
            "slope {degrees:+}: AccX {:.3} AngY {:.2} deg fsr {:.2} kg | truth pos {:.3?} pitch {:.2} yaw {:.3} deg fallen {} | {:.1}x real time",
            acc_x / n,
            (ang_y / n).to_degrees(),
            fsr / n,
            truth.torso.position,
            truth.torso.pitch.to_degrees(),
            truth.torso.yaw.to_degrees(),
            truth.fallen,
            cycles as f64 * 0.012 / elapsed
        );
    }
    Ok(())
}
