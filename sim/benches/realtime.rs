//! Real-time factor of the full-body simulator: one 12 ms LoLA cycle per iteration while the robot walks
//! open-loop with `control::walk` (default sensor noise, actuation noise and backlash; no random pushes, so
//! the robot stays on its feet and the measurement does not drift into lying-on-the-ground contacts).
//! Real-time factor = 12 ms / time per cycle, printed after the criterion report, for the actuated arms
//! (the default) and the rigid arms side by side, so one run shows what the arm joints cost.
//! Run: `cargo bench -p sim --bench realtime`.

use std::time::{Duration, Instant};

use control::walk::WalkEngine;
use criterion::{Criterion, criterion_group, criterion_main};
use protocol::Actuation;
use sim::{ArmModel, DisturbanceConfig, SimConfig, Simulation};

struct Walker {
    simulation: Simulation,
    engine: WalkEngine,
    command: Actuation,
}

impl Walker {
    fn new(arms: ArmModel) -> Option<Walker> {
        let config = SimConfig {
            arms,
            disturbances: DisturbanceConfig {
                push_rate: 0.0,
                ..DisturbanceConfig::default()
            },
            ..SimConfig::default()
        };
        let simulation = Simulation::new(config).ok()?;
        let mut engine = WalkEngine::new();
        engine.set_program(control::gait::default_flat_program()).ok()?;
        Some(Walker {
            simulation,
            engine,
            command: sim::stand_actuation(),
        })
    }

    fn cycle(&mut self) -> protocol::BodySensors {
        let output = self.engine.step(Duration::from_millis(12));
        self.command.position.legs = output.legs.map(|v| v as f32);
        let sensors = self.simulation.step(&self.command);
        if self.simulation.ground_truth().fallen {
            self.simulation.reset();
        }
        sensors
    }
}

fn cycle(criterion: &mut Criterion) {
    let Some(mut walker) = Walker::new(ArmModel::Actuated) else {
        eprintln!("realtime: the default simulator or gait did not build");
        return;
    };
    criterion.bench_function("sim_cycle_12ms_full_body_walking", |bencher| {
        bencher.iter(|| walker.cycle());
    });

    // A direct measurement over 20 simulated seconds, for the real-time factor; the two arm models
    // alternate in 5 s slices so that a busy machine slows both alike.
    let (Some(mut actuated), Some(mut rigid)) =
        (Walker::new(ArmModel::Actuated), Walker::new(ArmModel::Rigid))
    else {
        return;
    };
    let mut elapsed = [0.0; 2];
    let slices = 4u32;
    let cycles_per_slice = 417u32;
    for _ in 0..slices {
        for (index, walker) in [&mut actuated, &mut rigid].into_iter().enumerate() {
            let start = Instant::now();
            for _ in 0..cycles_per_slice {
                std::hint::black_box(walker.cycle());
            }
            elapsed[index] += start.elapsed().as_secs_f64();
        }
    }
    for (name, seconds) in [("actuated arms", elapsed[0]), ("rigid arms", elapsed[1])] {
        let per_cycle = seconds / f64::from(slices * cycles_per_slice);
        println!(
            "realtime: {:.3} ms per 12 ms cycle = {:.1}x real time (timestep {:?}, walking, {name})",
            per_cycle * 1e3,
            0.012 / per_cycle,
            SimConfig::default().timestep
        );
    }
}

criterion_group!(benches, cycle);
criterion_main!(benches);
