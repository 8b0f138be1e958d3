//! Walk a course through the whole robot core (station, executor with its balance stabiliser, simulator in
//! lockstep, default pushes), with the stabiliser on or off, and report falls and distance per seed.
//!
//! `cargo run -p session --release --example balance -- COURSE SECONDS SEEDS on|off|both`
//! e.g. `... -- uphill:4 120 1,2,3,4 both`. The station is the one `lab tdsm online` walks with (the gait
//! database, terrain recognition choosing the gait). `BALANCE='{"ankle_pitch_gain":0.2}'` overrides the
//! stabiliser's defaults for tuning runs (serde, missing fields take the defaults); `QUIET=1` walks without
//! pushes, noise or backlash, `NO_PUSHES=1` without pushes only; `TRACE=1` prints the torso's true pitch and roll, the
//! gyroscope, the centre of mass and the feet every cycle (one seed at a time). `GAIT='{"hip_height":0.175}'` changes
//! these gait parameters in all three database gaits (flat, uphill, downhill), `GAIT_UPHILL` (and
//! `GAIT_FLAT`, `GAIT_DOWNHILL`) in one of them, after `GAIT`. Development seeds only:
//! the seeds of `lab/evaluation/terrain.json`'s test set and steering's scored seeds must not be walked.

use std::time::Duration;

use control::walk::BalanceConfig;
use session::lockstep::LockstepConfig;
use session::lockstep::walk::{Corrector, Demonstration, WalkPlan, run_walk};
use session::setup::WalkChoice;

type Error = Box<dyn std::error::Error + Send + Sync>;

/// Corrects nothing; keeps the simulator's last torso pose to say which way a fall went (reporting only:
/// nothing on the robot reads it).
#[derive(Default)]
struct Watcher {
    last: Option<sim::TorsoPose>,
    /// `TRACE=1`: print a line of truth and IMU every cycle (for one seed at a time).
    trace: bool,
}

impl Corrector for Watcher {
    fn correction(&mut self, _frame: &protocol::SensorFrame) -> Option<protocol::HipCorrection> {
        None
    }

    fn demonstrate(&mut self, _frame: &protocol::SensorFrame, truth: &sim::GroundTruth) -> Demonstration {
        self.last = Some(truth.torso);
        if self.trace {
            let com = truth.centre_of_mass;
            let feet = &truth.feet;
            let push = truth.last_push.map_or(0.0, |push| push.direction.to_degrees());
            println!(
                "trace t {:.3} yaw {:+.3} pitch {:+.3} roll {:+.3} gyro_y {:+.2} gyro_x {:+.2} com_x {:.3} com_y {:+.3} torso_x {:.3} feet L {:.3}{} R {:.3}{} pushes {} dir {push:.0} phase {}",
                truth.time.as_secs_f64(),
                truth.torso.yaw,
                truth.torso.pitch,
                truth.torso.roll,
                _frame.imu.gyroscope.y,
                _frame.imu.gyroscope.x,
                com[0],
                com[1],
                truth.torso.position[0],
                feet.left.distance,
                if feet.left.in_contact() { "*" } else { " " },
                feet.right.distance,
                if feet.right.in_contact() { "*" } else { " " },
                truth.pushes,
                _frame.phase.map_or(-1, |phase| i32::from(phase.index)),
            );
            // The sagittal leg joints' tracking: measured minus commanded angle, and the motor current
            // (the simulator's estimated PD torque / 1.25 N·m/A, so 4 A is the 5 N·m limit).
            if let Some(target) = &_frame.target {
                let error = target.error(&_frame.position);
                let (left, right) = (&error.legs.left, &error.legs.right);
                let (cl, cr) = (&_frame.current.legs.left, &_frame.current.legs.right);
                println!(
                    "joints t {:.3} err hip {:+.3} {:+.3} knee {:+.3} {:+.3} ankle {:+.3} {:+.3} A hip {:.2} {:.2} knee {:.2} {:.2} ankle {:.2} {:.2}",
                    truth.time.as_secs_f64(),
                    left.hip_pitch,
                    right.hip_pitch,
                    left.knee_pitch,
                    right.knee_pitch,
                    left.ankle_pitch,
                    right.ankle_pitch,
                    cl.hip_pitch,
                    cr.hip_pitch,
                    cl.knee_pitch,
                    cr.knee_pitch,
                    cl.ankle_pitch,
                    cr.ankle_pitch,
                );
            }
        }
        Demonstration {
            hips: None,
            feet: None,
        }
    }
}

/// Which way the torso went, from its pitch and roll at the end: "back", "forward", "left", "right".
fn direction(pose: Option<sim::TorsoPose>) -> &'static str {
    match pose {
        None => "?",
        Some(pose) if pose.pitch.abs() >= pose.roll.abs() => {
            if pose.pitch > 0.0 {
                "forward"
            } else {
                "back"
            }
        }
        Some(pose) => {
            if pose.roll > 0.0 {
                "right"
            } else {
                "left"
            }
        }
    }
}

/// Seeds no tuning run may walk: terrain's test set and steering's scored square and sideways seeds.
const RESERVED: [std::ops::RangeInclusive<u64>; 7] = [
    9201..=9210,
    9101..=9110,
    9001..=9010,
    8001..=8010,
    7001..=7010,
    100..=109,
    200..=209,
];

fn main() -> Result<(), Error> {
    let arguments: Vec<String> = std::env::args().collect();
    let course_text = arguments.get(1).map_or("flat", String::as_str);
    let course = sim::Course::parse(course_text)?;
    let seconds: f64 = arguments
        .get(2)
        .map_or(Ok(120.0), |text| text.parse())
        .map_err(|error| format!("SECONDS {:?}: {error}", arguments.get(2)))?;
    let seeds = arguments
        .get(3)
        .map_or("1", String::as_str)
        .split(',')
        .map(|text| {
            text.trim()
                .parse::<u64>()
                .map_err(|error| format!("seed {text:?}: {error}"))
        })
        .collect::<Result<Vec<u64>, String>>()?;
    if let Some(seed) = seeds
        .iter()
        .find(|seed| RESERVED.iter().any(|range| range.contains(seed)))
    {
        return Err(
            format!("seed {seed} is a reserved test or scored seed: walk development seeds only").into(),
        );
    }
    let modes: &[bool] = match arguments.get(4).map_or("both", String::as_str) {
        "on" => &[true],
        "off" => &[false],
        "both" => &[false, true],
        other => return Err(format!("mode {other:?}: expected on, off or both").into()),
    };
    let tuned: BalanceConfig = match std::env::var("BALANCE") {
        Ok(json) => serde_json::from_str(&json).map_err(|error| format!("BALANCE {json:?}: {error}"))?,
        Err(_) => BalanceConfig::default(),
    };
    let mut station = session::setup::station_config(&WalkChoice::Gait)?;
    for (own, parameters) in [
        ("GAIT_FLAT", &mut station.gaits.flat),
        ("GAIT_UPHILL", &mut station.gaits.uphill),
        ("GAIT_DOWNHILL", &mut station.gaits.downhill),
    ] {
        for name in ["GAIT", own] {
            if let Ok(json) = std::env::var(name) {
                *parameters =
                    with_changes(parameters, &json).map_err(|error| format!("{name} {json:?}: {error}"))?;
            }
        }
    }
    for &on in modes {
        let balance = if on { tuned } else { BalanceConfig::off() };
        let label = if on { "on " } else { "off" };
        // Two walks at a time: the machine has two cores.
        let results = seeds
            .chunks(2)
            .flat_map(|pair| {
                std::thread::scope(|scope| {
                    let handles: Vec<_> = pair
                        .iter()
                        .map(|&seed| {
                            let mut config =
                                LockstepConfig::with_simulator(course.clone(), seed, station.clone());
                            config.executor.balance = balance;
                            // QUIET=1: no pushes, noise or backlash, to tell the slope from the pushes.
                            if std::env::var("QUIET").is_ok_and(|value| value == "1") {
                                config.sim.disturbances = sim::DisturbanceConfig::none();
                            }
                            // NO_PUSHES=1: the default noise and backlash, but no pushes.
                            if std::env::var("NO_PUSHES").is_ok_and(|value| value == "1") {
                                config.sim.disturbances.push_rate = 0.0;
                            }
                            scope.spawn(move || walk(config, seconds))
                        })
                        .collect();
                    handles
                        .into_iter()
                        .map(|handle| {
                            handle
                                .join()
                                .unwrap_or_else(|_| Err("a walk thread panicked".to_owned()))
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect::<Vec<_>>();
        let (mut falls, mut distance) = (0, 0.0);
        for result in results {
            let (summary, way) = result?;
            // The last push that started before the fall, and how long before it.
            let push = summary.fall_time_s.and_then(|fall| {
                summary
                    .pushes
                    .iter()
                    .rev()
                    .find(|push| push.start_s <= fall)
                    .map(|push| {
                        format!(
                            ", last push {:.2} s before from {:.0}°",
                            fall - push.start_s,
                            push.direction_deg
                        )
                    })
            });
            falls += u32::from(summary.fell);
            distance += summary.distance_m;
            println!(
                "balance {label} {course_text} seed {}: {:.2} m, {}{}",
                summary.seed,
                summary.distance_m,
                summary
                    .fall_time_s
                    .map_or(format!("no fall in {seconds} s"), |time| format!(
                        "fell {way} at {time:.1} s"
                    )),
                push.unwrap_or_default()
            );
        }
        println!(
            "balance {label} {course_text}: {falls}/{} fell within {seconds} s, {distance:.1} m in all",
            seeds.len()
        );
    }
    Ok(())
}

/// `parameters` with the fields of the JSON object `changes` replaced.
fn with_changes(
    parameters: &protocol::GaitParameters,
    changes: &str,
) -> Result<protocol::GaitParameters, Error> {
    let mut value = serde_json::to_value(parameters)?;
    let changes: serde_json::Map<String, serde_json::Value> = serde_json::from_str(changes)?;
    let Some(fields) = value.as_object_mut() else {
        return Err("gait parameters are not a JSON object".into());
    };
    for (key, change) in changes {
        if !fields.contains_key(&key) {
            return Err(format!("no gait parameter {key:?}").into());
        }
        fields.insert(key, change);
    }
    Ok(serde_json::from_value(value)?)
}

/// One walk, and which way it fell.
fn walk(
    config: LockstepConfig,
    seconds: f64,
) -> Result<(session::lockstep::walk::WalkSummary, &'static str), String> {
    let seed = config.sim.seed;
    let mut watcher = Watcher {
        trace: std::env::var("TRACE").is_ok_and(|value| value == "1"),
        ..Watcher::default()
    };
    let plan = WalkPlan::standing_first(Duration::from_secs_f64(seconds));
    let summary =
        run_walk(config, &plan, None, &mut watcher).map_err(|error| format!("seed {seed}: {error}"))?;
    Ok((summary, direction(watcher.last)))
}
