//! Issue 19's steering targets in the lockstep simulator, each asserting the target: the station, the
//! robot core's executor (with its own gyroscope heading hold) and the simulator in one loop, a scripted
//! operator steering through `OperatorEvent::Steer`, the simulator's heading assist off, calm settings
//! (the default sensor noise, actuation noise and backlash, no pushes).
//!
//! CI runs one seed per target (two for sideways); the ignored `steering_figures` runs ten seeds of the
//! square and the sideways walk and prints every figure docs/gait.md reports:
//! `cargo test -p session --test steering -- --ignored --nocapture steering_figures`.

use std::f64::consts::FRAC_PI_2;
use std::time::Duration;

use control::station::StationConfig;
use protocol::WalkVelocity;
use session::lockstep::LockstepConfig;
use session::lockstep::walk::{NoCorrection, VelocitySchedule, WalkPlan, WalkSummary, run_course, run_walk};
use sim::{Course, DisturbanceConfig, HeadingAssist};

/// The scripted operator's turn rate, rad/s.
const TURN_RATE: f32 = 0.3;
/// Forward speed on the square's sides, m/s.
const SIDE_SPEED: f32 = 0.1;
/// How long the robot stands, armed, before the operator asks it to walk: 1.5 s of standing up and 3.5 s
/// still, over which it learns its gyroscope's bias (`robot::heading`).
const STAND: Duration = session::lockstep::walk::STAND_TO_LEARN_BIAS;

fn calm(seed: u64) -> LockstepConfig {
    let gaits = session::setup::gait_choices().expect("shipped gait database");
    let mut config = LockstepConfig::with_simulator(Course::flat(), seed, StationConfig::new(gaits))
        .with_disturbances(DisturbanceConfig {
            push_rate: 0.0,
            ..DisturbanceConfig::default()
        });
    config.sim.heading_assist = HeadingAssist::none();
    config
}

fn velocity(forward: f32, left: f32, turn: f32) -> WalkVelocity {
    WalkVelocity { forward, left, turn }
}

fn seconds(value: f64) -> Duration {
    Duration::from_secs_f64(value)
}

/// Walk `schedule` (or cruise, if it is empty) for `walk` seconds after the walk request.
fn course(seed: u64, schedule: &VelocitySchedule, walk: f64) -> WalkSummary {
    course_with(calm(seed), schedule, walk)
}

fn course_with(config: LockstepConfig, schedule: &VelocitySchedule, walk: f64) -> WalkSummary {
    // The robot stands STAND seconds first, learning its gyroscope's bias.
    let schedule = VelocitySchedule {
        walk_after: Some(STAND),
        ..schedule.clone()
    };
    let plan = WalkPlan::for_duration(STAND + seconds(walk));
    let summary = run_course(config, &plan, &schedule, None, &mut NoCorrection).expect("lockstep walk");
    assert_eq!(summary.heading_assist, None, "the heading assist must be off");
    summary
}

/// The displacement in the frame of the start heading: (along, across).
fn along_and_across(summary: &WalkSummary, start_yaw: f64) -> (f64, f64) {
    let [x, y] = summary.displacement_m;
    let (sin, cos) = start_yaw.sin_cos();
    (cos * x + sin * y, -sin * x + cos * y)
}

/// Forward, turn 90°, four times: (duration, request) legs of the scripted operator.
fn square() -> VelocitySchedule {
    let side = f64::from(1.0 / SIDE_SPEED);
    let quarter = FRAC_PI_2 / f64::from(TURN_RATE);
    let mut legs = Vec::new();
    for _ in 0..4 {
        legs.push((seconds(side), velocity(SIDE_SPEED, 0.0, 0.0)));
        legs.push((seconds(quarter), velocity(0.0, 0.0, TURN_RATE)));
    }
    VelocitySchedule::legs(&legs)
}

fn sideways() -> VelocitySchedule {
    VelocitySchedule::legs(&[(seconds(10.0), velocity(0.0, 0.05, 0.0))])
}

fn distance_from_start(summary: &WalkSummary) -> f64 {
    let [x, y] = summary.displacement_m;
    x.hypot(y)
}

#[test]
fn a_straight_minute_holds_its_heading_and_line() {
    let summary = course(1, &VelocitySchedule::default(), 60.0);
    let (along, across) = along_and_across(&summary, 0.0);
    let drift = summary.heading_change_rad.to_degrees();
    println!(
        "straight 60 s: {along:.3} m along, {across:.3} m across, heading {drift:.2}° (estimated {:.2}°)",
        summary.estimated_heading_change_rad.to_degrees()
    );
    assert!(!summary.fell, "{summary:?}");
    assert!(drift.abs() <= 5.0, "heading drifted {drift:.2}° in a minute");
    assert!(along > 1.0, "only {along:.3} m");
    assert!(
        across.abs() <= 0.10 * along,
        "{across:.3} m across over {along:.3} m"
    );
}

/// The scripted operators of `lab tdsm online`, `station run` and `lab collect` stand first
/// (`WalkPlan::standing_first`): asked to walk at 2 s, before the heading hold has learned its gyroscope's
/// bias, the same walk turns by the bias (development seed 4 draws about 0.015 rad/s).
#[test]
fn a_walk_that_stands_first_holds_the_heading_that_an_early_walk_loses() {
    let walk = 25.0;
    let standing = run_walk(
        calm(4),
        &WalkPlan::standing_first(STAND + seconds(walk)),
        None,
        &mut NoCorrection,
    )
    .expect("lockstep walk");
    let early = run_walk(
        calm(4),
        &WalkPlan::for_duration(session::lockstep::walk::WALK_AFTER + seconds(walk)),
        None,
        &mut NoCorrection,
    )
    .expect("lockstep walk");
    let (held, lost) = (
        standing.heading_change_rad.to_degrees(),
        early.heading_change_rad.to_degrees(),
    );
    println!("{walk} s straight: stood first {held:.2}°, walked at 2 s {lost:.2}°");
    assert!(!standing.fell && !early.fell, "{standing:?} {early:?}");
    // Seed 4 measured 3.84° against 26.29°.
    assert!(held.abs() <= 5.0, "stood first and still turned {held:.2}°");
    assert!(
        lost.abs() >= 3.0 * held.abs(),
        "the early walk turned {lost:.2}°, not much more than {held:.2}°: is the bias learned sooner now?"
    );
}

#[test]
fn forward_at_the_limit_walks_at_least_a_tenth_of_a_metre_per_second() {
    let summary = course(
        2,
        &VelocitySchedule::default().then(Duration::ZERO, velocity(0.15, 0.0, 0.0)),
        20.0,
    );
    let (along, _) = along_and_across(&summary, 0.0);
    let speed = along / 20.0;
    println!("forward at 0.15 m/s asked: {speed:.3} m/s over 20 s");
    assert!(!summary.fell, "{summary:?}");
    assert!(speed >= 0.1, "{speed:.3} m/s");
}

#[test]
fn turning_in_place_by_ninety_degrees() {
    let quarter = FRAC_PI_2 / f64::from(TURN_RATE);
    let schedule = VelocitySchedule::legs(&[(seconds(quarter), velocity(0.0, 0.0, TURN_RATE))]);
    let summary = course(3, &schedule, 15.0);
    let turned = summary.heading_change_rad.to_degrees();
    println!(
        "turn in place: {turned:.2}° in 15 s, moved {:.3} m",
        distance_from_start(&summary)
    );
    assert!(!summary.fell, "{summary:?}");
    assert!((turned - 90.0).abs() <= 10.0, "turned {turned:.2}°");
}

#[test]
fn a_scripted_square_ends_near_its_start() {
    let schedule = square();
    let walk = schedule.end().as_secs_f64() + 3.0;
    let summary = course(4, &schedule, walk);
    let miss = distance_from_start(&summary);
    println!(
        "square: ends {miss:.3} m from the start, heading {:.1}°",
        summary.heading_change_rad.to_degrees()
    );
    assert!(!summary.fell, "{summary:?}");
    assert!(miss <= 0.15, "ended {miss:.3} m from the start");
}

#[test]
fn sideways_half_a_metre() {
    for seed in [5, 6] {
        let summary = course(seed, &sideways(), 13.0);
        let (along, across) = along_and_across(&summary, 0.0);
        println!("sideways seed {seed}: {across:.3} m left, {along:.3} m along");
        assert!(!summary.fell, "{summary:?}");
        assert!((across - 0.5).abs() <= 0.10, "seed {seed}: {across:.3} m left");
    }
}

/// Ten seeds of the square and of the sideways walk (about a minute of CPU in a debug build).
#[test]
#[ignore]
fn steering_figures() {
    let (mut square_done, mut sideways_done) = (0, 0);
    for seed in 0..10 {
        let schedule = square();
        let summary = course(100 + seed, &schedule, schedule.end().as_secs_f64() + 3.0);
        let miss = distance_from_start(&summary);
        println!(
            "square seed {}: fell {}, ends {miss:.3} m from the start, heading {:.1}°",
            100 + seed,
            summary.fell,
            summary.heading_change_rad.to_degrees()
        );
        square_done += u32::from(!summary.fell && miss <= 0.15);
        let summary = course(200 + seed, &sideways(), 13.0);
        let (along, across) = along_and_across(&summary, 0.0);
        println!(
            "sideways seed {}: fell {}, {across:.3} m left, {along:.3} m along",
            200 + seed,
            summary.fell
        );
        sideways_done += u32::from(!summary.fell && (across - 0.5).abs() <= 0.10);
    }
    println!("square: {square_done} of 10 within target; sideways: {sideways_done} of 10 within target");
    assert!(square_done >= 9 && sideways_done >= 9);
}

/// How well the robot's gyroscope heading follows the truth, with and without sensor noise:
/// `cargo test -p session --test steering -- --ignored --nocapture heading_estimate`.
#[test]
#[ignore]
fn heading_estimate() {
    let bias_only = sim::NoiseConfig {
        gyroscope_bias: sim::NoiseConfig::default().gyroscope_bias,
        ..sim::NoiseConfig::none()
    };
    let without_bias = sim::NoiseConfig {
        gyroscope_bias: 0.0,
        ..sim::NoiseConfig::default()
    };
    for (name, noise) in [
        ("no noise", sim::NoiseConfig::none()),
        ("gyroscope bias only", bias_only),
        ("default noise without the gyroscope bias", without_bias),
        ("default noise", sim::NoiseConfig::default()),
    ] {
        let mut config = calm(1);
        config.sim.noise = noise;
        let summary = course_with(config, &VelocitySchedule::default(), 30.0);
        println!(
            "{name}: truth {:.2}°, estimate {:.2}° after 30 s",
            summary.heading_change_rad.to_degrees(),
            summary.estimated_heading_change_rad.to_degrees()
        );
    }
}

type Matrix = [[f64; 3]; 3];

fn rotation(pose: &sim::TorsoPose) -> Matrix {
    let (sy, cy) = pose.yaw.sin_cos();
    let (sp, cp) = pose.pitch.sin_cos();
    let (sr, cr) = pose.roll.sin_cos();
    [
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ]
}

/// z of the body-frame rotation vector from `a` to `b` (small angles).
fn body_z_increment(a: &Matrix, b: &Matrix) -> f64 {
    // d = aᵀ b
    let d = |i: usize, j: usize| (0..3).map(|k| a[k][i] * b[k][j]).sum::<f64>();
    0.5 * (d(1, 0) - d(0, 1))
}

/// Where the heading estimate's error comes from, cycle by cycle, in one walk per noise setting: the
/// gyroscope's sum against the true body-frame rotation (`ideal`, from successive true torso poses) and the
/// true heading, the learned bias against the stand's own rates. `BUDGET_SEEDS=1,2`, `BUDGET_WALK=60`,
/// `BUDGET_STAND=12`, `BUDGET_CONFIG=default`, `BUDGET_TRACE=1` (cycle by cycle) and `BUDGET_BIAS=1`:
/// `cargo test -p session --test steering -- --ignored --nocapture heading_error_budget`.
#[test]
#[ignore]
fn heading_error_budget() {
    use control::station::OperatorEvent;
    let seeds: Vec<u64> = std::env::var("BUDGET_SEEDS")
        .ok()
        .map(|s| s.split(',').filter_map(|v| v.parse().ok()).collect())
        .unwrap_or_else(|| vec![1]);
    let walk_seconds: f64 = std::env::var("BUDGET_WALK")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(30.0);
    let configs = [
        ("none", sim::NoiseConfig::none()),
        ("default", sim::NoiseConfig::default()),
        (
            "gyro only",
            sim::NoiseConfig {
                gyroscope_bias: sim::NoiseConfig::default().gyroscope_bias,
                gyroscope_noise: sim::NoiseConfig::default().gyroscope_noise,
                gyroscope_resolution: sim::NoiseConfig::default().gyroscope_resolution,
                ..sim::NoiseConfig::none()
            },
        ),
        (
            "gyro white only",
            sim::NoiseConfig {
                gyroscope_noise: sim::NoiseConfig::default().gyroscope_noise,
                ..sim::NoiseConfig::none()
            },
        ),
        (
            "default without gyro white",
            sim::NoiseConfig {
                gyroscope_noise: 0.0,
                ..sim::NoiseConfig::default()
            },
        ),
    ];
    let only = std::env::var("BUDGET_CONFIG").ok();
    for seed in seeds {
        for (name, noise) in configs.iter() {
            if only.as_deref().is_some_and(|o| o != *name) {
                continue;
            }
            let mut config = calm(seed);
            config.sim.noise = *noise;
            let mut lockstep = session::lockstep::Lockstep::new(config).expect("lockstep");
            let dt = 0.012;
            let walk_at = std::env::var("BUDGET_STAND")
                .ok()
                .and_then(|v| v.parse().ok())
                .map_or(STAND, seconds);
            let end = walk_at + seconds(walk_seconds);
            let mut previous: Option<Matrix> = None;
            let (mut sum_gz, mut sum_ideal, mut sum_euler_true, mut sum_euler_fused) = (0.0, 0.0, 0.0, 0.0);
            let mut start: Option<(f64, f64)> = None;
            let mut walked = false;
            let mut switches = 0;
            let mut last_truth = 0.0;
            let mut last_estimate = 0.0;
            let mut bias_at_walk = 0.0;
            let (mut learned, mut stand_gz, mut stand_ideal, mut stand_n) = (0.0, 0.0, 0.0, 0.0);
            while lockstep.now() < end {
                let now = lockstep.now();
                let mut events = Vec::new();
                if now.is_zero() {
                    events.push(OperatorEvent::Arm);
                } else if now >= walk_at && !walked {
                    walked = true;
                    events.push(OperatorEvent::Walk);
                }
                let report = lockstep.cycle(&events, None);
                if report.output.telemetry.gait_switch.is_some() {
                    switches += 1;
                }
                let pose = report.truth.torso;
                let r = rotation(&pose);
                let imu = report.frame.imu;
                let (gy, gz) = (f64::from(imu.gyroscope.y), f64::from(imu.gyroscope.z));
                if walked {
                    if start.is_none() {
                        start = Some((pose.yaw, 0.0));
                    } else if let Some(p) = previous.as_ref() {
                        sum_gz += gz * dt;
                        sum_ideal += body_z_increment(p, &r);
                        let (sr, cr) = pose.roll.sin_cos();
                        sum_euler_true += (sr * gy + cr * gz) / pose.pitch.cos() * dt;
                        let (fr, fp) = (f64::from(imu.angles.roll), f64::from(imu.angles.pitch));
                        sum_euler_fused += (fr.sin() * gy + fr.cos() * gz) / fp.cos() * dt;
                    }
                    last_truth = pose.yaw;
                }
                let previous_ideal = previous.as_ref().map_or(0.0, |p| body_z_increment(p, &r));
                let kinematic = robot::heading::stance_yaw(&report.frame.position);
                if std::env::var("BUDGET_TRACE").is_ok() && now < walk_at + seconds(1.0) {
                    println!(
                        "trace {:.3} gx {:.5} gy {:.5} gz {:.5} ideal {:.5} roll {:.4} pitch {:.4} yaw {:.5} kin {:.5}",
                        now.as_secs_f64(),
                        imu.gyroscope.x,
                        gy,
                        gz,
                        previous_ideal / dt,
                        pose.roll,
                        pose.pitch,
                        pose.yaw,
                        kinematic
                    );
                }
                previous = Some(r);
                if !walked {
                    bias_at_walk = lockstep.heading_estimate();
                    learned = lockstep.heading_hold().bias();
                    if now >= seconds(2.0) {
                        stand_gz += gz;
                        stand_ideal += previous_ideal;
                        stand_n += 1.0;
                    }
                }
                last_estimate = lockstep.heading_estimate();
                if std::env::var("BUDGET_BIAS").is_ok() && now < walk_at + seconds(1.0) {
                    println!(
                        "bias {:.3} {:.5} gz {gz:.5}",
                        now.as_secs_f64(),
                        lockstep.heading_hold().bias()
                    );
                }
            }
            let (start_yaw, _) = start.unwrap_or((0.0, 0.0));
            let truth = (last_truth - start_yaw).to_degrees();
            let estimate = (last_estimate - bias_at_walk).to_degrees();
            println!(
                "seed {seed} {name}: truth {truth:.2}° estimate {estimate:.2}° | Σgz {:.2}° Σideal_z {:.2}° Σeuler(true angles) {:.2}° Σeuler(fused) {:.2}° switches {switches} | learned bias {learned:.5} stand mean gz {:.5} stand ideal rate {:.5} walk (gz-ideal) {:.5}",
                sum_gz.to_degrees(),
                sum_ideal.to_degrees(),
                sum_euler_true.to_degrees(),
                sum_euler_fused.to_degrees(),
                stand_gz / stand_n,
                stand_ideal / stand_n / dt,
                (sum_gz - sum_ideal) / walk_seconds,
            );
        }
    }
}

/// Development seeds (not the scored 100–109 and 200–209): `STEERING_SEEDS=500,501 STEERING_COURSE=straight`
/// (or `square`, `sideways`, `turn`), for tuning without looking at the scored seeds.
#[test]
#[ignore]
fn development_seeds() {
    let seeds: Vec<u64> = std::env::var("STEERING_SEEDS")
        .ok()
        .map(|s| s.split(',').filter_map(|v| v.parse().ok()).collect())
        .unwrap_or_else(|| (500..510).collect());
    let which = std::env::var("STEERING_COURSE").unwrap_or_else(|_| "straight".to_string());
    for seed in seeds {
        let (schedule, walk) = match which.as_str() {
            "square" => {
                let schedule = square();
                let walk = schedule.end().as_secs_f64() + 3.0;
                (schedule, walk)
            }
            "sideways" => (sideways(), 13.0),
            "turn" => (
                VelocitySchedule::legs(&[(
                    seconds(FRAC_PI_2 / f64::from(TURN_RATE)),
                    velocity(0.0, 0.0, TURN_RATE),
                )]),
                15.0,
            ),
            _ => (VelocitySchedule::default(), 60.0),
        };
        let summary = course(seed, &schedule, walk);
        let (along, across) = along_and_across(&summary, 0.0);
        println!(
            "{which} seed {seed}: fell {}, {along:.3} m along, {across:.3} m across, from start {:.3} m, heading {:.2}° (estimated {:.2}°)",
            summary.fell,
            distance_from_start(&summary),
            summary.heading_change_rad.to_degrees(),
            summary.estimated_heading_change_rad.to_degrees()
        );
    }
}
