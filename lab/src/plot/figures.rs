//! Writes `docs/figures/sim_signals_{flat,uphill,downhill}.png`: the 7 IMU signals the terrain classifier
//! reads (AngX, AngY, GyrX, GyrY, AccX, AccY, AccZ) over three walk periods of the default open-loop gait in
//! the simulator, periods overlaid as in the TDSM paper's Fig. 5. A documented run, not a check:
//! `cargo test -p nao-lab --release plot::figures -- --ignored`.

use std::path::PathBuf;
use std::time::Duration;

use control::walk::WalkEngine;
use protocol::{GaitTag, WalkProgram};
use sim::{Course, DisturbanceConfig, SimConfig, Simulation};

use super::{ChartLabels, Panel, Point, Series, line_panels};

const SIGNALS: [(&str, &str); 7] = [
    ("AngX", "rad"),
    ("AngY", "rad"),
    ("GyrX", "rad/s"),
    ("GyrY", "rad/s"),
    ("AccX", "m/s²"),
    ("AccY", "m/s²"),
    ("AccZ", "m/s²"),
];

fn record(course: &str) -> Result<Vec<Panel>, Box<dyn std::error::Error>> {
    let config = SimConfig {
        course: Course::parse(course)?,
        seed: 1,
        disturbances: DisturbanceConfig::none(),
        ..SimConfig::default()
    };
    let mut simulation = Simulation::new(config)?;
    let parameters = control::gait::default_parameters();
    let period = parameters.period_seconds();
    let mut engine = WalkEngine::new();
    engine.set_program(WalkProgram::Gait {
        tag: GaitTag::Flat,
        parameters,
    })?;
    let mut command = sim::stand_actuation();
    let settle = 4.0 * period;
    let periods = 3;
    let mut panels: Vec<Panel> = SIGNALS
        .iter()
        .map(|(name, unit)| Panel {
            labels: ChartLabels {
                title: (*name).to_owned(),
                x_axis: "time in period (s)".to_owned(),
                y_axis: (*unit).to_owned(),
            },
            series: (1..=periods)
                .map(|p| Series {
                    label: format!("period {p}"),
                    points: Vec::new(),
                })
                .collect(),
        })
        .collect();
    let cycles = ((settle + f64::from(periods) * period) / 0.012) as usize;
    for cycle in 0..cycles {
        let output = engine.step(Duration::from_millis(12));
        command.position.legs = output.legs.map(|v| v as f32);
        command.position.hip_yaw_pitch = output.hip_yaw_pitch as f32;
        let sensors = simulation.step(&command);
        let time = cycle as f64 * 0.012 - settle;
        if time < 0.0 {
            continue;
        }
        let index = ((time / period) as usize).min(periods as usize - 1);
        let x = time - index as f64 * period;
        let imu = sensors.imu;
        let values = [
            imu.angles.roll,
            imu.angles.pitch,
            imu.gyroscope.x,
            imu.gyroscope.y,
            imu.accelerometer.x,
            imu.accelerometer.y,
            imu.accelerometer.z,
        ];
        for (panel, value) in panels.iter_mut().zip(values) {
            panel.series[index].points.push(Point {
                x,
                y: f64::from(value),
            });
        }
    }
    if simulation.ground_truth().fallen {
        return Err(format!("the robot fell while recording {course}").into());
    }
    Ok(panels)
}

#[test]
#[ignore = "writes docs/figures; run with --ignored"]
fn write_sim_signal_figures() -> Result<(), Box<dyn std::error::Error>> {
    let directory = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../docs/figures");
    std::fs::create_dir_all(&directory)?;
    for (name, course, title) in [
        ("flat", "flat", "Simulated NAO, default gait, flat ground"),
        ("uphill", "uphill:4", "Simulated NAO, flat gait, 4° uphill"),
        ("downhill", "downhill:4", "Simulated NAO, flat gait, 4° downhill"),
    ] {
        let panels = record(course)?;
        line_panels(
            &directory.join(format!("sim_signals_{name}.png")),
            title,
            &panels,
            4,
        )?;
    }
    Ok(())
}
