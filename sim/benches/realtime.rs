//! Real-time factor of the full-body simulator: one 12 ms LoLA cycle per iteration, standing with the
//! default noise and disturbances. Real-time factor = 12 ms / measured time per cycle; it is printed
//! after the criterion report. Run: `cargo bench -p sim --bench realtime`.

use std::time::Instant;

use criterion::{Criterion, criterion_group, criterion_main};
use sim::{SimConfig, Simulation};

fn cycle(criterion: &mut Criterion) {
    let Ok(mut simulation) = Simulation::new(SimConfig::default()) else {
        eprintln!("realtime: the default simulator did not build");
        return;
    };
    let stand = sim::stand_actuation();
    criterion.bench_function("sim_cycle_12ms_full_body", |bencher| {
        bencher.iter(|| simulation.step(&stand));
    });

    // A direct measurement over 10 simulated seconds, for the real-time factor.
    let Ok(mut simulation) = Simulation::new(SimConfig::default()) else {
        return;
    };
    let cycles = 833u32;
    let start = Instant::now();
    for _ in 0..cycles {
        std::hint::black_box(simulation.step(&stand));
    }
    let per_cycle = start.elapsed().as_secs_f64() / f64::from(cycles);
    println!(
        "realtime: {:.3} ms per 12 ms cycle = {:.1}x real time (timestep {:?})",
        per_cycle * 1e3,
        0.012 / per_cycle,
        SimConfig::default().timestep
    );
}

criterion_group!(benches, cycle);
criterion_main!(benches);
