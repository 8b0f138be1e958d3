//! Criterion benchmarks of the walking hot path: one body cycle of gait plus inverse kinematics for both
//! legs (target ≤ 5 µs), and one `WalkEngine::step` while walking and while playing back a cycle.

use std::hint::black_box;
use std::time::Duration;

use control::gait::{NAO_LEG, default_parameters, joints_at};
use control::walk::WalkEngine;
use criterion::{Criterion, criterion_group, criterion_main};
use protocol::{GaitTag, LegJoints, WalkCycle, WalkProgram};

fn gait_and_inverse_kinematics(criterion: &mut Criterion) {
    let parameters = default_parameters();
    let mut time = 0.0;
    criterion.bench_function("gait + IK, one body cycle", |bencher| {
        bencher.iter(|| {
            time = (time + 0.012) % parameters.period_seconds();
            black_box(joints_at(black_box(&parameters), &NAO_LEG, black_box(time)))
        })
    });
}

fn engine_step(criterion: &mut Criterion) {
    let mut engine = WalkEngine::new();
    let program = WalkProgram::Gait {
        tag: GaitTag::Flat,
        parameters: default_parameters(),
    };
    if engine.set_program(program).is_ok() {
        criterion.bench_function("WalkEngine::step, gait", |bencher| {
            bencher.iter(|| black_box(engine.step(black_box(Duration::from_millis(12)))))
        });
    }
    let cycle = WalkCycle {
        sample_time: 0.02,
        mean: vec![WalkEngine::stand_pose().map(|value| value as f32); 50],
        variance: vec![LegJoints::splat(0.0); 50],
        phase_count: 32,
    };
    let mut engine = WalkEngine::new();
    if engine.set_program(WalkProgram::Playback(cycle)).is_ok() {
        criterion.bench_function("WalkEngine::step, playback", |bencher| {
            bencher.iter(|| black_box(engine.step(black_box(Duration::from_millis(12)))))
        });
    }
}

criterion_group!(benches, gait_and_inverse_kinematics, engine_step);
criterion_main!(benches);
