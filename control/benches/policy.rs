//! Benchmarks of the per-cycle correction path: IMU smoothing, policy evaluation (linear and the 256-bin
//! learned table) and the demonstrator's reaction, which all run every 12 ms body cycle; plus learning a
//! table from 30,000 samples (the paper's ten-minute session), which runs offline.
//!
//!     cargo bench -p control --bench policy

use std::hint::black_box;
use std::time::Duration;

use control::demonstrator::{Demonstrator, DemonstratorConfig};
use control::policy::{DemonstrationSample, LearningConfig, evaluate, learn};
use control::smoothing::ImuSmoother;
use criterion::{Criterion, criterion_group, criterion_main};
use protocol::{
    CorrectionPolicy, HipCorrection, HipTerms, Imu, LinearTerm, PolicyInput, TorsoAngles, Vector3,
};

fn reading(step: u64) -> Imu {
    let phase = step as f32 * 0.07;
    Imu {
        accelerometer: Vector3::new(2.0 * phase.sin(), 1.5 * phase.cos(), -9.8),
        gyroscope: Vector3::new(0.1 * phase.cos(), 0.05, 0.0),
        angles: TorsoAngles {
            roll: 0.05 * phase.sin(),
            pitch: 0.04 * phase.cos(),
        },
    }
}

fn samples(count: u64) -> Vec<DemonstrationSample> {
    (0..count)
        .map(|step| {
            let imu = reading(step);
            DemonstrationSample {
                imu,
                correction: HipCorrection {
                    left_roll: -0.01 * imu.accelerometer.x,
                    left_pitch: -0.01 * imu.accelerometer.y,
                    right_roll: -0.01 * imu.accelerometer.x,
                    right_pitch: -0.01 * imu.accelerometer.y,
                },
            }
        })
        .collect()
}

fn benches(criterion: &mut Criterion) {
    let mut smoother = ImuSmoother::default();
    let mut step = 0_u64;
    criterion.bench_function("smooth_imu_mean_of_5", |bench| {
        bench.iter(|| {
            step += 1;
            black_box(smoother.push(black_box(&reading(step))))
        })
    });

    let term = |input| LinearTerm {
        input,
        gain: -0.3,
        offset: 0.0,
    };
    let linear = CorrectionPolicy::Linear {
        terms: HipTerms {
            left_roll: term(PolicyInput::TorsoRoll),
            left_pitch: term(PolicyInput::TorsoPitch),
            right_roll: term(PolicyInput::TorsoRoll),
            right_pitch: term(PolicyInput::TorsoPitch),
        },
        interval: 1,
    };
    let imu = reading(17);
    criterion.bench_function("evaluate_linear", |bench| {
        bench.iter(|| black_box(evaluate(black_box(&linear), black_box(&imu), black_box(4))))
    });

    let training = samples(30_000);
    let config = LearningConfig::default();
    let learned = match learn(&training, &config) {
        Ok(learned) => learned.policy,
        Err(error) => {
            eprintln!("learning the benchmark table failed: {error}");
            return;
        }
    };
    criterion.bench_function("evaluate_binned_256", |bench| {
        bench.iter(|| black_box(evaluate(black_box(&learned), black_box(&imu), black_box(4))))
    });

    let mut demonstrator = match Demonstrator::new(DemonstratorConfig::default()) {
        Ok(demonstrator) => demonstrator,
        Err(error) => {
            eprintln!("demonstrator: {error}");
            return;
        }
    };
    let mut time = Duration::ZERO;
    criterion.bench_function("demonstrator_observe", |bench| {
        bench.iter(|| {
            time += Duration::from_millis(12);
            black_box(demonstrator.observe(time, black_box(&imu)))
        })
    });

    criterion.bench_function("learn_30000_samples", |bench| {
        bench.iter(|| black_box(learn(black_box(&training), &config).map(|learned| learned.samples_used)))
    });
}

criterion_group!(policy, benches);
criterion_main!(policy);
