//! How much the headline figures move when the servo gains change: the table in
//! docs/experiments/servo-sensitivity.md.
//!
//! `cargo run -p sim --release --example servo_sensitivity -- [SEEDS] [SECONDS] [all]` (defaults 6 seeds
//! of 60 s). For each servo setting (the default K = 200 N·m/rad, D = 10 N·m·s/rad scaled by ±50 %
//! together, the identified 21.1 / 1.084, and with `all` also K and D scaled one at a time) it measures, with the heading assist on (the
//! simulator's default so far) and off (`HeadingAssist::none()`):
//!
//! - the distance of a quiet 30 s open-loop walk (`control::gait::default_parameters()`, no disturbances);
//! - under the default disturbances (pushes of 1.25 N·s about every 3 s), over SEEDS runs of SECONDS: the
//!   mean distance walked before falling or the end, and falls per minute of walking (a run ends at its
//!   fall, so this is falls over the minutes walked);
//! - the standing torso pitch's standard deviation over 30 s of the start pose on flat ground, without
//!   pushes and with them (the assist does not act on a robot that does not turn, so it is measured once).
//!
//! Only the servo gains change; the torque limit stays at 5 N·m.

use std::time::Duration;

use control::walk::WalkEngine;
use sim::{Course, DisturbanceConfig, HeadingAssist, ServoConfig, SimConfig, Simulation};

/// One row of the table.
struct Setting {
    label: &'static str,
    servo: ServoConfig,
}

fn settings(all: bool) -> Vec<Setting> {
    let base = ServoConfig::default();
    let scaled = |k: f64, d: f64| ServoConfig {
        stiffness: base.stiffness * k,
        damping: base.damping * d,
        ..base
    };
    let mut rows = vec![
        Setting {
            label: "K, D × 0.5",
            servo: scaled(0.5, 0.5),
        },
        Setting {
            label: "default (K 200, D 10)",
            servo: base,
        },
        Setting {
            label: "K, D × 1.5",
            servo: scaled(1.5, 1.5),
        },
        Setting {
            label: "identified (K 21.1, D 1.084)",
            servo: ServoConfig {
                stiffness: 21.1,
                damping: 1.084,
                ..base
            },
        },
    ];
    if !all {
        return rows;
    }
    rows.extend([
        Setting {
            label: "K × 0.5",
            servo: scaled(0.5, 1.0),
        },
        Setting {
            label: "K × 1.5",
            servo: scaled(1.5, 1.0),
        },
        Setting {
            label: "D × 0.5",
            servo: scaled(1.0, 0.5),
        },
        Setting {
            label: "D × 1.5",
            servo: scaled(1.0, 1.5),
        },
    ]);
    rows
}

/// Walk open-loop for `seconds`; returns the distance along the course and whether it fell.
fn walk(config: SimConfig, seconds: f64) -> Result<(f64, f64, bool), Box<dyn std::error::Error>> {
    let mut simulation = Simulation::new(config)?;
    let mut engine = WalkEngine::new();
    engine.set_program(control::gait::default_flat_program())?;
    let mut command = sim::stand_actuation();
    for _ in 0..(seconds / 0.012) as usize {
        let output = engine.step(Duration::from_millis(12));
        command.position.legs = output.legs.map(|v| v as f32);
        command.position.hip_yaw_pitch = output.hip_yaw_pitch as f32;
        simulation.step(&command);
        if simulation.ground_truth().fallen {
            break;
        }
    }
    let truth = simulation.ground_truth();
    Ok((truth.distance, truth.time.as_secs_f64(), truth.fallen))
}

/// Standard deviation of the true torso pitch over 30 s of the start pose on flat ground.
fn stand_pitch_std(config: SimConfig) -> Result<(f64, bool), Box<dyn std::error::Error>> {
    let mut simulation = Simulation::new(config)?;
    let stand = sim::stand_actuation();
    let mut pitch = Vec::with_capacity(2500);
    for _ in 0..2500 {
        simulation.step(&stand);
        let truth = simulation.ground_truth();
        if truth.fallen {
            break;
        }
        pitch.push(truth.torso.pitch);
    }
    let n = pitch.len().max(1) as f64;
    let mean = pitch.iter().sum::<f64>() / n;
    let variance = pitch.iter().map(|p| (p - mean).powi(2)).sum::<f64>() / n;
    Ok((variance.sqrt(), simulation.ground_truth().fallen))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arguments: Vec<String> = std::env::args().collect();
    let seeds: u64 = arguments.get(1).map_or(Ok(6), |a| a.parse())?;
    let seconds: f64 = arguments.get(2).map_or(Ok(60.0), |a| a.parse())?;
    let all = arguments.get(3).is_some_and(|a| a == "all");
    println!(
        "| servo | assist | quiet 30 s walk (m) | pushed: mean distance (m) | pushed: falls/min | pushed: runs fallen | standing pitch std, no pushes (rad) | standing pitch std, pushes (rad) |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for setting in settings(all) {
        let base = SimConfig {
            course: Course::flat(),
            servo: setting.servo,
            ..SimConfig::default()
        };
        let quiet_stand = SimConfig {
            disturbances: DisturbanceConfig {
                push_rate: 0.0,
                ..DisturbanceConfig::default()
            },
            ..base.clone()
        };
        let (still, still_fell) = stand_pitch_std(quiet_stand)?;
        let (pushed_std, pushed_fell) = stand_pitch_std(base.clone())?;
        for (assist_label, assist) in [("on", HeadingAssist::default()), ("off", HeadingAssist::none())] {
            let quiet = SimConfig {
                disturbances: DisturbanceConfig::none(),
                heading_assist: assist,
                ..base.clone()
            };
            let (quiet_distance, _, quiet_fell) = walk(quiet, 30.0)?;
            let (mut distance, mut minutes, mut falls) = (0.0, 0.0, 0u32);
            for seed in 0..seeds {
                let config = SimConfig {
                    seed,
                    heading_assist: assist,
                    ..base.clone()
                };
                let (d, t, fell) = walk(config, seconds)?;
                distance += d;
                minutes += t / 60.0;
                falls += u32::from(fell);
            }
            println!(
                "| {} | {assist_label} | {quiet_distance:.2}{} | {:.2} | {:.2} | {falls}/{seeds} | {still:.4}{} | {pushed_std:.4}{} |",
                setting.label,
                if quiet_fell { " (fell)" } else { "" },
                distance / seeds.max(1) as f64,
                f64::from(falls) / minutes.max(1e-9),
                if still_fell { " (fell)" } else { "" },
                if pushed_fell { " (fell)" } else { "" },
            );
        }
    }
    Ok(())
}
