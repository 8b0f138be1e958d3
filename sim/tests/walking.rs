//! Stepping with the real gait engine (`control::walk`): the open-loop walk advances on flat ground and on
//! ±5° without falling when nothing disturbs it, pushes make it fall now and then, and the heading assist
//! experiment (off by default, named here) turns it onto the heading it holds.

use std::time::Duration;

use control::walk::WalkEngine;
use protocol::{GaitTag, WalkProgram};
use sim::{Course, DisturbanceConfig, SimConfig, Simulation};

/// Walk for `seconds` (stopping at a fall) and return the ground truth at the end.
fn walk(config: SimConfig, seconds: f64) -> Result<sim::GroundTruth, Box<dyn std::error::Error>> {
    let mut simulation = Simulation::new(config)?;
    let mut engine = WalkEngine::new();
    engine.set_program(WalkProgram::Gait {
        tag: GaitTag::Flat,
        parameters: control::gait::default_parameters(),
    })?;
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
    Ok(simulation.ground_truth())
}

#[test]
fn undisturbed_open_loop_walk_advances_on_flat_and_slopes() -> Result<(), Box<dyn std::error::Error>> {
    for course in [Course::flat(), Course::slope(5.0), Course::slope(-5.0)] {
        let config = SimConfig {
            course: course.clone(),
            disturbances: DisturbanceConfig::none(),
            ..SimConfig::default()
        };
        let truth = walk(config, 8.0)?;
        assert!(!truth.fallen, "fell on {course}: {truth:?}");
        // The default gait covers about 8 cm/s on flat ground; uphill it is slower.
        assert!(truth.distance > 0.3, "only {} m on {course}", truth.distance);
        assert!(truth.torso_height > 0.25, "{truth:?}");
    }
    Ok(())
}

#[test]
fn strong_pushes_topple_the_open_loop_walk() -> Result<(), Box<dyn std::error::Error>> {
    let config = SimConfig {
        disturbances: DisturbanceConfig {
            push_rate: 1.0,
            push_impulse: 2.0,
            ..DisturbanceConfig::default()
        },
        ..SimConfig::default()
    };
    let truth = walk(config, 15.0)?;
    assert!(
        truth.fallen,
        "2 N·s pushes every second should topple an uncorrected walk: {truth:?}"
    );
    assert!(truth.pushes >= 1);
    Ok(())
}

#[test]
fn the_heading_assist_experiment_turns_the_walk_onto_its_heading() -> Result<(), Box<dyn std::error::Error>> {
    let target = 0.15;
    let config = |heading_assist| SimConfig {
        disturbances: DisturbanceConfig::none(),
        heading_assist,
        ..SimConfig::default()
    };
    // The experiment, named: a torque from the simulator's true yaw that no real robot has.
    // With HipYawPitch actuated the torque also turns the pelvises against their servos, so the walk
    // comes round more slowly than with the rigid hip (0.08 of 0.15 rad after 12 s): give it 24 s.
    let steered = walk(
        config(sim::HeadingAssist {
            heading: target,
            ..sim::HeadingAssist::experiment()
        }),
        24.0,
    )?;
    // The default is off.
    let free = walk(
        SimConfig {
            disturbances: DisturbanceConfig::none(),
            ..SimConfig::default()
        },
        12.0,
    )?;
    assert!(!steered.fallen && !free.fallen, "{steered:?} {free:?}");
    // Without the assist and without the robot's heading hold (not in this loop) the quiet walk turns
    // only by its own slips; with it, the walk swings round to the held heading.
    assert!(
        free.torso.yaw.abs() < 0.05,
        "free walk turned to {} rad",
        free.torso.yaw
    );
    assert!(
        (steered.torso.yaw - target).abs() < 0.05,
        "steered walk at {} rad, wanted {target}",
        steered.torso.yaw
    );
    Ok(())
}
