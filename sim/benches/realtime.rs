//! Real-time factor of the full-body simulator: one 12 ms LoLA cycle per iteration while the robot walks
//! open-loop with `control::walk` (default sensor noise, actuation noise and backlash; no random pushes, so
//! the robot stays on its feet and the measurement does not drift into lying-on-the-ground contacts).
//! Real-time factor = 12 ms / time per cycle, printed after the criterion report.
//! Run: `cargo bench -p sim --bench realtime`.

use std::time::{Duration, Instant};

use control::walk::WalkEngine;
use criterion::{Criterion, criterion_group, criterion_main};
use protocol::{Actuation, GaitTag, WalkProgram};
use sim::{DisturbanceConfig, SimConfig, Simulation};

struct Walker {
    simulation: Simulation,
    engine: WalkEngine,
    command: Actuation,
}

impl Walker {
    fn new() -> Option<Walker> {
        let config = SimConfig {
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
    let Some(mut walker) = Walker::new() else {
        eprintln!("realtime: the default simulator or gait did not build");
        return;
    };
    criterion.bench_function("sim_cycle_12ms_full_body_walking", |bencher| {
        bencher.iter(|| walker.cycle());
    });

    // A direct measurement over 20 simulated seconds, for the real-time factor.
    let Some(mut walker) = Walker::new() else { return };
    let cycles = 1667u32;
    let start = Instant::now();
    for _ in 0..cycles {
        std::hint::black_box(walker.cycle());
    }
    let per_cycle = start.elapsed().as_secs_f64() / f64::from(cycles);
    println!(
        "realtime: {:.3} ms per 12 ms cycle = {:.1}x real time (timestep {:?}, walking)",
        per_cycle * 1e3,
        0.012 / per_cycle,
        SimConfig::default().timestep
    );
}

criterion_group!(benches, cycle);
criterion_main!(benches);
