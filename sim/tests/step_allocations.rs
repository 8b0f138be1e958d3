//! Heap allocations per 12 ms cycle of an open-loop walk with actuated arms, with the mass matrices
//! rebuilt every substep (upstream), every second substep, once per physics step and as the default
//! configuration says (once per step, or earlier after fast motion) (`Simulation::set_mass_matrix_interval`,
//! vendor/rapier3d/PATCHED.md item 13), all with semi-implicit velocity terms: the per-step rebuild only
//! skips work, so it must not allocate more. And the default's explicit velocity terms (item 15) must
//! allocate less than the same walk with semi-implicit ones: the energy guard that the implicit terms need
//! allocates its vectors every substep. A counting global allocator (this test binary only) counts every
//! allocation and reallocation.

use std::alloc::System;
use std::time::Duration;

use control::walk::WalkEngine;
use sim::{ArmModel, DisturbanceConfig, SimConfig, Simulation};
use stats_alloc::{INSTRUMENTED_SYSTEM, Region, StatsAlloc};

// The workspace forbids unsafe code; `stats_alloc` wraps the system allocator and counts (as
// `logs/examples/recorder_heap` does).
#[global_allocator]
static GLOBAL: &StatsAlloc<System> = &INSTRUMENTED_SYSTEM;

/// Cycles walked before counting (the walk starts, contacts and buffers settle).
const WARM_UP: usize = 200;
/// Cycles counted.
const COUNTED: usize = 200;

/// Allocations per cycle over `COUNTED` cycles of the walk after `WARM_UP`, the mass matrices rebuilt
/// every `interval` substeps (4: once per physics step) without the motion limit, or (`None`) as the
/// default configuration says; the velocity terms explicit below `explicit_rate` (0: never).
fn allocations_per_cycle(interval: Option<u32>, explicit_rate: f64) -> f64 {
    let config = SimConfig {
        arms: ArmModel::Actuated,
        disturbances: DisturbanceConfig {
            push_rate: 0.0,
            ..DisturbanceConfig::default()
        },
        ..SimConfig::default()
    };
    let mut simulation = Simulation::new(config).expect("the default simulation builds");
    simulation.set_explicit_velocity_rate(explicit_rate);
    if let Some(interval) = interval {
        simulation.set_mass_matrix_interval(interval);
        simulation.set_mass_matrix_motion_limit(0.0);
    }
    let mut engine = WalkEngine::new();
    engine
        .set_program(control::gait::default_flat_program())
        .expect("the default gait is accepted");
    let mut command = sim::stand_actuation();
    let mut cycle = |simulation: &mut Simulation| {
        let output = engine.step(Duration::from_millis(12));
        command.position.legs = output.legs.map(|v| v as f32);
        std::hint::black_box(simulation.step(&command));
    };
    for _ in 0..WARM_UP {
        cycle(&mut simulation);
    }
    let region = Region::new(GLOBAL);
    for _ in 0..COUNTED {
        cycle(&mut simulation);
    }
    let stats = region.change();
    assert!(!simulation.ground_truth().fallen, "the walk fell");
    (stats.allocations + stats.reallocations) as f64 / COUNTED as f64
}

#[test]
fn mass_matrix_once_per_step_allocates_no_more() {
    let every_substep = allocations_per_cycle(Some(1), 0.0);
    let every_second = allocations_per_cycle(Some(2), 0.0);
    let per_step = allocations_per_cycle(Some(4), 0.0);
    let implicit = allocations_per_cycle(None, 0.0);
    let default_rate = SimConfig::default().explicit_velocity_rate;
    let default = allocations_per_cycle(None, default_rate);
    println!(
        "allocations per 12 ms cycle, semi-implicit velocity terms: every substep {every_substep:.2}, every \
         second substep {every_second:.2}, once per step {per_step:.2}, the default rebuilds \
         {implicit:.2}; the default (explicit below {default_rate} rad/s) {default:.2}"
    );
    assert!(
        implicit <= every_substep,
        "the default rebuilds allocate {implicit:.2} per cycle, every substep {every_substep:.2}"
    );
    assert!(
        every_second <= every_substep,
        "every second substep allocates {every_second:.2} per cycle, every substep {every_substep:.2}"
    );
    assert!(
        per_step <= every_substep,
        "once per step allocates {per_step:.2} per cycle, every substep {every_substep:.2}"
    );
    assert!(
        default < implicit,
        "the default allocates {default:.2} per cycle, with semi-implicit terms {implicit:.2}"
    );
}
