//! What the simulator's speed knobs cost in fidelity: for each arm model, physics timestep and solver
//! substep count (and with the soles' grip, `SimConfig::stiction`, on and off), an open-loop flat walk (default noise, no pushes) for a fixed time, printing the time per
//! 12 ms cycle, the real-time factor, the distance walked and the largest torso tilt, side by side with
//! the default configuration in the same run (configurations alternate in slices, so a busy machine slows
//! them alike). Run: `cargo run --release -p sim --example speed -- [SECONDS]`.

use std::time::{Duration, Instant};

use control::walk::WalkEngine;
use protocol::{Actuation, GaitTag, WalkProgram};
use sim::{ArmModel, DisturbanceConfig, SimConfig, Simulation};

struct Variant {
    name: String,
    simulation: Simulation,
    engine: WalkEngine,
    command: Actuation,
    elapsed: f64,
    max_tilt: f64,
    fell: bool,
}

fn variant(arms: ArmModel, timestep_ms: u64, solver_iterations: u32, stiction: bool) -> Option<Variant> {
    let config = SimConfig {
        stiction,
        arms,
        timestep: Duration::from_millis(timestep_ms),
        solver_iterations,
        disturbances: DisturbanceConfig {
            push_rate: 0.0,
            ..DisturbanceConfig::default()
        },
        ..SimConfig::default()
    };
    let simulation = Simulation::new(config).ok()?;
    let mut engine = WalkEngine::new();
    engine
        .set_program(WalkProgram::Gait {
            tag: GaitTag::Flat,
            parameters: control::gait::default_parameters(),
        })
        .ok()?;
    let arms = match arms {
        ArmModel::Actuated => "actuated",
        ArmModel::Rigid => "rigid",
    };
    Some(Variant {
        name: format!(
            "arms {arms:8} step {timestep_ms:2} ms  substeps {solver_iterations}{}",
            if stiction { "" } else { "  soles' grip off" }
        ),
        simulation,
        engine,
        command: sim::stand_actuation(),
        elapsed: 0.0,
        max_tilt: 0.0,
        fell: false,
    })
}

impl Variant {
    fn run(&mut self, cycles: u32) {
        let start = Instant::now();
        for _ in 0..cycles {
            if self.fell {
                break;
            }
            let output = self.engine.step(Duration::from_millis(12));
            self.command.position.legs = output.legs.map(|v| v as f32);
            std::hint::black_box(self.simulation.step(&self.command));
            let truth = self.simulation.ground_truth();
            self.max_tilt = self.max_tilt.max(truth.torso.tilt());
            self.fell = truth.fallen;
        }
        self.elapsed += start.elapsed().as_secs_f64();
    }
}

fn main() {
    let seconds: f64 = std::env::args()
        .nth(1)
        .and_then(|text| text.parse().ok())
        .unwrap_or(20.0);
    let mut variants: Vec<Variant> = [
        (ArmModel::Actuated, 4, 4, true),
        (ArmModel::Rigid, 4, 4, true),
        (ArmModel::Actuated, 4, 4, false),
        (ArmModel::Rigid, 4, 4, false),
        (ArmModel::Actuated, 4, 2, true),
        (ArmModel::Actuated, 4, 1, true),
        (ArmModel::Actuated, 6, 2, true),
        (ArmModel::Actuated, 6, 3, true),
        (ArmModel::Actuated, 12, 4, true),
        (ArmModel::Actuated, 12, 6, true),
        (ArmModel::Rigid, 6, 2, true),
    ]
    .into_iter()
    .filter_map(|(arms, step, iterations, stiction)| variant(arms, step, iterations, stiction))
    .collect();
    let slices = 10u32;
    let cycles = (seconds / 0.012 / f64::from(slices)).round() as u32;
    for _ in 0..slices {
        for variant in &mut variants {
            variant.run(cycles);
        }
    }
    println!("{seconds} s open-loop flat walk, no pushes, seed 0");
    for variant in &variants {
        let truth = variant.simulation.ground_truth();
        let done = variant.simulation.time().as_secs_f64();
        let per_cycle = variant.elapsed / (done / 0.012);
        println!(
            "{}: {:.3} ms/cycle = {:5.1}x real time; walked {:.3} m in {:.1} s, max tilt {:.3} rad{}",
            variant.name,
            per_cycle * 1e3,
            0.012 / per_cycle,
            truth.distance,
            done,
            variant.max_tilt,
            if variant.fell { ", FELL" } else { "" }
        );
    }
}
