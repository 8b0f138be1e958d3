//! Physics check of the walking: the simulator and the walk engine in lockstep (no network, no agent),
//! measuring how far the robot walks along the course and whether it falls.
//!
//! The targets of issue 5: the default (flat) gait walks 60 s on flat ground without falling and with
//! clear forward progress; the matching database gait does the same on ±4° and ±5°; playback of the
//! extracted flat walk cycle walks as well as the gait (within 15 % of its distance). How the flat gait
//! does on slopes is measured by the ignored `flat_gait_on_slopes` test. Each run simulates 60 s without
//! pushes, a few seconds of CPU. Measured figures are in docs/gait.md.
//!
//! The simulator's heading assist is off (its default); the walk holds its heading as the agent does, with
//! the robot core's own gyroscope heading hold (`robot::heading::HeadingHold`) feeding the gait's turn
//! correction. Playback has no steering and walks open-loop.

use calibration::gait_database::{GaitDatabase, shipped_path};
use calibration::walk_cycle::{WalkCycleFile, shipped_directory};
use control::walk::WalkEngine;
use protocol::{Actuation, GaitParameters, GaitTag, WalkProgram};
use robot::heading::HeadingHold;
use session::lockstep::walk::STAND_TO_LEARN_BIAS;
use sim::{Course, DisturbanceConfig, SimConfig, Simulation, stand_actuation};

/// What one lockstep run did.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Outcome {
    /// Distance along the course at the end, m.
    distance: f64,
    /// When the robot fell, if it did.
    fall_time: Option<f64>,
    /// Heading at the end, degrees.
    heading_degrees: f64,
    /// Lateral drift at the end, m.
    lateral: f64,
}

/// Stand [`STAND_TO_LEARN_BIAS`] (the heading hold learns its gyroscope's bias while the robot stands:
/// a walk asked for sooner holds a heading integrated from the raw rate and turns by the bias, docs/gait.md),
/// then walk `program` for `seconds` (or until a fall).
fn walk(course: Course, program: WalkProgram, seconds: f64, seed: u64) -> Outcome {
    let config = SimConfig {
        course,
        seed,
        disturbances: DisturbanceConfig::none(),
        ..SimConfig::default()
    };
    let mut simulation = Simulation::new(config).expect("simulator config");
    let mut engine = WalkEngine::new();
    let mut actuation: Actuation = stand_actuation();
    let cycle = sim::CYCLE;
    let start_cycle = (STAND_TO_LEARN_BIAS.as_secs_f64() / cycle.as_secs_f64()).round() as u64;
    let cycles = start_cycle + (seconds / cycle.as_secs_f64()).round() as u64;
    let mut program = Some(program);
    let mut fall_time = None;
    let mut heading = HeadingHold::default();
    let mut sensors = simulation.step(&actuation);
    for index in 0..cycles {
        if index == start_cycle
            && let Some(program) = program.take()
        {
            engine.set_program(program).expect("program accepted");
            heading.begin_walk();
        }
        heading.update(cycle.as_secs_f64(), &sensors.imu, index < start_cycle);
        let turn = engine
            .executed_velocity()
            .map_or(0.0, |velocity| f64::from(velocity.turn));
        engine.set_turn_correction(heading.correction(cycle.as_secs_f64(), turn));
        let output = engine.step(cycle);
        actuation.position.legs = output.legs.map(|value| value as f32);
        actuation.position.hip_yaw_pitch = output.hip_yaw_pitch as f32;
        sensors = simulation.step(&actuation);
        if simulation.ground_truth().fallen {
            fall_time = Some(index as f64 * cycle.as_secs_f64());
            break;
        }
    }
    let truth = simulation.ground_truth();
    Outcome {
        distance: truth.distance,
        fall_time,
        heading_degrees: truth.torso.yaw.to_degrees(),
        lateral: truth.torso.position[1],
    }
}

fn database() -> GaitDatabase {
    GaitDatabase::load(&shipped_path()).expect("shipped gait database")
}

fn gait(tag: GaitTag) -> WalkProgram {
    let entry = database().for_tag(tag).cloned().expect("database entry");
    WalkProgram::Gait {
        tag,
        parameters: entry.parameters,
    }
}

/// 60 s without a fall and at least `minimum` metres along the course.
fn assert_walks(outcome: Outcome, minimum: f64, what: &str) {
    println!("{what}: {outcome:?}");
    assert_eq!(outcome.fall_time, None, "{what} fell: {outcome:?}");
    assert!(outcome.distance > minimum, "{what} only walked {outcome:?}");
}

#[test]
fn the_default_gait_and_its_extracted_cycle_walk_a_minute_on_flat_ground() {
    assert_eq!(
        database().for_tag(GaitTag::Flat).map(|entry| entry.parameters),
        Some(control::gait::default_parameters()),
        "the database's flat gait is the default gait"
    );
    let gait = walk(Course::flat(), gait(GaitTag::Flat), 60.0, 1);
    assert_walks(gait, 3.0, "flat gait on flat ground");
    let file = WalkCycleFile::load(&shipped_directory().join("flat.json")).expect("shipped walk cycle");
    let playback = walk(Course::flat(), WalkProgram::Playback(file.cycle), 60.0, 1);
    assert_walks(playback, 3.0, "playback of the flat cycle on flat ground");
    assert!(
        (playback.distance - gait.distance).abs() < 0.15 * gait.distance,
        "playback {playback:?} vs gait {gait:?}"
    );
}

/// Seeds of the +5° minute. On +5° this gait falls on a few seeds whatever the simulator's integrator (3
/// of 51, seeds 21–71, with the default; 7 of 51 with semi-implicit velocity terms: `uphill_over_seeds`,
/// docs/sim.md "Speed", fifth round), so one seed would fail by chance after any change that moves the
/// chaotic walk. Of five seeds at that rate, two fall with a probability of about 3 %; two falls mean
/// the gait got worse.
const UPHILL_FIVE_DEGREE_SEEDS: [u64; 5] = [2, 3, 4, 5, 6];

#[test]
fn the_uphill_gait_walks_a_minute_up_four_and_five_degrees() {
    // +4°: no seed of 51 fell.
    let outcome = walk(Course::slope(4.0), gait(GaitTag::Uphill), 60.0, 2);
    assert_walks(outcome, 3.0, "uphill gait on +4°");
    let outcomes: Vec<(u64, Outcome)> = UPHILL_FIVE_DEGREE_SEEDS
        .iter()
        .map(|&seed| (seed, walk(Course::slope(5.0), gait(GaitTag::Uphill), 60.0, seed)))
        .collect();
    for (seed, outcome) in &outcomes {
        println!("uphill gait on +5°, seed {seed}: {outcome:?}");
    }
    let walked = outcomes
        .iter()
        .filter(|(_, outcome)| outcome.fall_time.is_none() && outcome.distance > 3.0)
        .count();
    assert!(
        walked + 1 >= UPHILL_FIVE_DEGREE_SEEDS.len(),
        "the uphill gait walked the +5° minute on only {walked} of {} seeds: {outcomes:?}",
        UPHILL_FIVE_DEGREE_SEEDS.len()
    );
}

#[test]
fn the_downhill_gait_walks_a_minute_down_four_and_five_degrees() {
    for degrees in [4.0, 5.0] {
        let outcome = walk(Course::slope(-degrees), gait(GaitTag::Downhill), 60.0, 3);
        assert_walks(outcome, 3.0, &format!("downhill gait on −{degrees}°"));
    }
}

/// How marginal the CI walks are, for the record (docs/sim.md, "Speed"): the uphill gait's minute on +4°
/// and +5° over seeds 21–71 (`SEEDS=21,22,.. ` for others), printing each fall. The CI test above walks
/// seed 2 only; on +5° this gait falls on some seeds, so a simulator change that moves the chaotic walk
/// can fail it by chance: count falls over the seeds before and after such a change.
/// `cargo test --release -p tests --test walking -- --ignored --nocapture uphill_over_seeds`
#[test]
#[ignore]
fn uphill_over_seeds() {
    let seeds: Vec<u64> = match std::env::var("SEEDS") {
        Ok(text) => text
            .split(',')
            .map(|seed| {
                seed.trim()
                    .parse()
                    .expect("SEEDS is a comma-separated list of seeds")
            })
            .collect(),
        Err(_) => (21..=71).collect(),
    };
    for degrees in [4.0, 5.0] {
        let mut falls = 0;
        for &seed in &seeds {
            let outcome = walk(Course::slope(degrees), gait(GaitTag::Uphill), 60.0, seed);
            if let Some(time) = outcome.fall_time {
                falls += 1;
                println!(
                    "+{degrees}°, seed {seed}: fell at {time:.1} s, heading {:.1}°",
                    outcome.heading_degrees
                );
            }
        }
        println!(
            "uphill gait on +{degrees}°: {falls} of {} seeds fell within the minute",
            seeds.len()
        );
    }
}

/// The flat gait on the slopes, for the record (docs/gait.md): it may fall or walk less.
/// `cargo test -p tests --test walking -- --ignored --nocapture flat_gait_on_slopes`
#[test]
#[ignore]
fn flat_gait_on_slopes() {
    for degrees in [-5.0, -4.0, 4.0, 5.0] {
        let outcome = walk(Course::slope(degrees), gait(GaitTag::Flat), 60.0, 4);
        println!("flat gait on {degrees:+}°: {outcome:?}");
    }
}

/// A tuning aid: `GAIT='{json GaitParameters}' COURSE=uphill:4 SECONDS=60 cargo test -p tests --test
/// walking -- --ignored --nocapture survey` runs one lockstep walk with the given parameters.
#[test]
#[ignore]
fn survey() {
    let parameters: GaitParameters = match std::env::var("GAIT") {
        Ok(text) => serde_json::from_str(&text).expect("GAIT is GaitParameters JSON"),
        Err(_) => control::gait::default_parameters(),
    };
    let course = Course::parse(&std::env::var("COURSE").unwrap_or_else(|_| "flat".into())).expect("COURSE");
    let seconds: f64 = std::env::var("SECONDS")
        .ok()
        .and_then(|text| text.parse().ok())
        .unwrap_or(60.0);
    let program = WalkProgram::Gait {
        tag: GaitTag::Custom,
        parameters,
    };
    let started = std::time::Instant::now();
    let outcome = walk(course, program, seconds, 5);
    println!("survey: {outcome:?} in {:?}", started.elapsed());
}
