//! Behaviour tests of the walk engine and walk-cycle extraction: smooth transitions, switches at period
//! boundaries, playback timing, sitting down, and extraction from irregular, gappy logs.

use std::time::Duration;

use protocol::{GaitParameters, GaitTag, LegJoints, ProgramKind, Side, WalkProgram};

use super::*;
use crate::gait::kinematics::check_limits;
use crate::gait::{NAO_LEG, default_parameters, joints_at, paper_parameters};

const BODY_CYCLE: Duration = Duration::from_millis(12);

fn largest_change(a: &LegJoints<f64>, b: &LegJoints<f64>) -> f64 {
    blend::largest(&a.zip_with(*b, |x, y| x - y))
}

fn within_limits(legs: &LegJoints<f64>) -> bool {
    check_limits(Side::Left, &legs.left).is_ok() && check_limits(Side::Right, &legs.right).is_ok()
}

fn gait(parameters: GaitParameters) -> WalkProgram {
    WalkProgram::Gait {
        tag: GaitTag::Flat,
        parameters,
    }
}

/// Step `seconds` and check every cycle moves every joint by less than `bound` and stays within limits.
fn run_smoothly(engine: &mut WalkEngine, seconds: f64, bound: f64) -> Vec<WalkOutput> {
    let mut previous = engine.last_output();
    let steps = (seconds / BODY_CYCLE.as_secs_f64()).round() as usize;
    (0..steps)
        .map(|_| {
            let output = engine.step(BODY_CYCLE);
            let change = largest_change(&previous, &output.legs);
            assert!(change < bound, "a joint jumped by {change} rad");
            assert!(within_limits(&output.legs), "{:?}", output.legs);
            previous = output.legs;
            output
        })
        .collect()
}

#[test]
fn a_new_engine_stands_still() {
    let mut engine = WalkEngine::new();
    let output = engine.step(BODY_CYCLE);
    assert_eq!(output.program, ProgramKind::Stand);
    assert_eq!(output.phase, None);
    assert_eq!(output.legs, WalkEngine::stand_pose());
    assert!(within_limits(&WalkEngine::stand_pose()) && within_limits(&WalkEngine::sit_pose()));
    assert!(
        WalkEngine::stand_pose().left.knee_pitch > 0.3,
        "the stand pose bends the knees"
    );
}

#[test]
fn walking_starts_smoothly_and_follows_the_gait_with_phases() {
    let mut engine = WalkEngine::new();
    engine.set_program(gait(default_parameters())).unwrap();
    let outputs = run_smoothly(&mut engine, 5.0, 0.05);
    assert!(outputs.iter().all(|output| output.program == ProgramKind::Gait));
    // After the blend the output is exactly the gait.
    let last = outputs.last().unwrap();
    let phase = last.phase.unwrap();
    let time =
        (f64::from(phase.index) + f64::from(phase.fraction)) / 32.0 * default_parameters().period_seconds();
    let parameters = default_parameters();
    let (swing, u) = crate::gait::trajectory::swing_at(&parameters, time);
    let straight = crate::gait::steps::HalfCycle::straight(&parameters, swing);
    let (hip_yaw_pitch, expected) = steering::joints_of(&parameters, &NAO_LEG, &straight, u).unwrap();
    assert!(largest_change(&expected, &last.legs) < 1e-4);
    assert!((hip_yaw_pitch - last.hip_yaw_pitch).abs() < 1e-4);
    // HipYawPitch only cancels the five-joint leg's small uncontrolled foot yaw (under a degree): the joints
    // stay close to the paper's five-joint solution.
    let paper = joints_at(&parameters, &NAO_LEG, time).unwrap();
    let difference = largest_change(&expected, &paper);
    println!(
        "straight gait: HipYawPitch {hip_yaw_pitch:.5} rad, {difference:.5} rad from the five-joint legs"
    );
    assert!(hip_yaw_pitch.abs() < 1f64.to_radians() && difference < 1f64.to_radians());
    // 417 cycles of 12 ms are 5.004 s: the period counter counts whole periods.
    let period = default_parameters().period_seconds();
    assert_eq!(phase.cycle, (5.004 / period).floor() as u64);
    let indices: Vec<u16> = outputs
        .iter()
        .take((period / BODY_CYCLE.as_secs_f64()).floor() as usize)
        .map(|output| output.phase.unwrap().index)
        .collect();
    assert!(
        indices
            .windows(2)
            .all(|pair| pair[1] == pair[0] || pair[1] == pair[0] + 1)
    );
    assert_eq!(indices.last(), Some(&31));
}

#[test]
fn gait_switches_wait_for_the_period_boundary_and_do_not_jump() {
    let mut engine = WalkEngine::new();
    engine.set_program(gait(default_parameters())).unwrap();
    run_smoothly(&mut engine, 1.3, 0.05);
    let crouched = GaitParameters {
        hip_height: 0.17,
        torso_pitch: 0.08,
        ..default_parameters()
    };
    engine.request_gait_switch(GaitTag::Uphill, crouched).unwrap();
    let outputs = run_smoothly(&mut engine, 2.0, 0.05);
    let switch = outputs
        .iter()
        .position(|output| output.switched_to.is_some())
        .unwrap();
    assert_eq!(outputs[switch].switched_to, Some(GaitTag::Uphill));
    assert_eq!(outputs[switch].phase.unwrap().cycle, 2);
    assert_eq!(outputs[switch - 1].phase.unwrap().cycle, 1);
    assert_eq!(
        outputs
            .iter()
            .filter(|output| output.switched_to.is_some())
            .count(),
        1
    );
    assert_eq!(engine.gait().map(|(tag, _)| tag), Some(GaitTag::Uphill));
}

#[test]
fn refused_programs_leave_the_engine_unchanged() {
    let mut engine = WalkEngine::new();
    let error = engine
        .request_gait_switch(GaitTag::Flat, default_parameters())
        .unwrap_err();
    assert!(matches!(
        error,
        WalkError::NotWalking {
            program: ProgramKind::Stand,
            ..
        }
    ));
    let broken = GaitParameters {
        hip_height: f64::NAN,
        ..default_parameters()
    };
    let error = engine.set_program(gait(broken)).unwrap_err();
    assert!(error.to_string().contains("hip_height"), "{error}");
    assert_eq!(engine.program_kind(), ProgramKind::Stand);
    engine.set_program(gait(default_parameters())).unwrap();
    assert!(engine.request_gait_switch(GaitTag::Uphill, broken).is_err());
    let bad_cycle = protocol::WalkCycle {
        sample_time: 0.01,
        mean: vec![],
        variance: vec![],
        phase_count: 32,
    };
    assert!(matches!(
        engine.set_program(WalkProgram::Playback(bad_cycle)),
        Err(WalkError::InvalidCycle(_))
    ));
    assert_eq!(engine.program_kind(), ProgramKind::Gait);
}

#[test]
fn sitting_down_is_an_interpolation_that_ends_in_the_sit_pose() {
    let mut engine = WalkEngine::new();
    engine.set_program(gait(default_parameters())).unwrap();
    run_smoothly(&mut engine, 1.7, 0.05);
    engine.set_program(WalkProgram::Sit).unwrap();
    let outputs = run_smoothly(&mut engine, 6.0, 0.02);
    assert_eq!(
        outputs.last().map(|output| output.legs),
        Some(WalkEngine::sit_pose())
    );
    assert!(
        outputs
            .iter()
            .all(|output| output.program == ProgramKind::Sit && output.phase.is_none())
    );
    engine.set_program(WalkProgram::Stand).unwrap();
    let outputs = run_smoothly(&mut engine, 4.0, 0.05);
    assert!(largest_change(&outputs[outputs.len() - 1].legs, &WalkEngine::stand_pose()) < 1e-12);
}

fn gait_log(parameters: &GaitParameters, seconds: f64, irregular: bool) -> Vec<CommandSample> {
    let mut engine = WalkEngine::new();
    engine.set_program(gait(*parameters)).unwrap();
    let mut time = Duration::ZERO;
    let mut samples = Vec::new();
    let mut step = 0u32;
    while time.as_secs_f64() < seconds {
        // A real log: 10–14 ms between frames, and every 37th frame lost.
        let dt = if irregular {
            Duration::from_micros(10_000 + u64::from(step * 7919 % 4000))
        } else {
            BODY_CYCLE
        };
        step += 1;
        time += dt;
        let output = engine.step(dt);
        if irregular && step.is_multiple_of(37) {
            continue;
        }
        if let Some(phase) = output.phase {
            samples.push(CommandSample {
                time,
                phase,
                commanded: output.legs.map(|value| value as f32),
            });
        }
    }
    samples
}

#[test]
fn extraction_recovers_the_gait_from_an_irregular_log_and_drops_partial_periods() {
    let parameters = default_parameters();
    let mut samples = gait_log(&parameters, 8.5, true);
    // A NaN breaks the period it is in.
    samples[500].commanded.left.knee_pitch = f32::NAN;
    let extraction = extract_walk_cycle(&samples, &ExtractionSettings::default()).unwrap();
    // Of the 9 periods, the last is partial and one is broken by the NaN.
    assert!(extraction.cycles_dropped >= 2, "{extraction:?}");
    assert!(extraction.cycles_used >= 6);
    assert!(
        (extraction.period.as_secs_f64() - parameters.period_seconds()).abs() < 0.01,
        "{:?}",
        extraction.period
    );
    let cycle = &extraction.cycle;
    validate_cycle(cycle).unwrap();
    assert_eq!(cycle.mean.len(), 52);
    // The first period is blended from the stand pose, which pulls the mean a little off the gait.
    for (step, mean) in cycle.mean.iter().enumerate() {
        let time = step as f64 / 52.0 * parameters.period_seconds();
        let expected = joints_at(&parameters, &NAO_LEG, time).unwrap();
        let error = largest_change(&expected, &mean.map(f64::from));
        assert!(error < 0.02, "timestep {step}: {error}");
    }
    // Playback of the extracted cycle reproduces the gait at the gait's timing.
    let mut engine = WalkEngine::new();
    engine.set_program(WalkProgram::Playback(cycle.clone())).unwrap();
    let outputs = run_smoothly(&mut engine, 3.0, 0.05);
    assert!(
        outputs
            .iter()
            .all(|output| output.program == ProgramKind::Playback)
    );
    // 3 s of a cycle as long as the gait's period: whole periods counted at the recorded timing.
    let periods = (3.0 / parameters.period_seconds()).floor() as u64;
    let last_phase = outputs.last().and_then(|output| output.phase);
    assert_eq!(last_phase.map(|phase| phase.cycle), Some(periods));
}

#[test]
fn extraction_refuses_logs_without_complete_periods() {
    let samples = gait_log(&paper_parameters(), 20.0, false);
    let error = extract_walk_cycle(&samples, &ExtractionSettings::default()).unwrap_err();
    assert!(
        matches!(
            error,
            ExtractionError::TooFewCycles {
                complete: 1,
                dropped: 1,
                required: 3
            }
        ),
        "{error}"
    );
    let settings = ExtractionSettings {
        timesteps: 1,
        ..ExtractionSettings::default()
    };
    assert!(extract_walk_cycle(&samples, &settings).is_err());
    assert!(extract_walk_cycle(&[], &ExtractionSettings::default()).is_err());
}

#[test]
fn huge_and_zero_steps_do_not_break_the_engine() {
    let mut engine = WalkEngine::new();
    engine.set_program(gait(default_parameters())).unwrap();
    let output = engine.step(Duration::from_secs(3600));
    assert!(within_limits(&output.legs));
    let periods = (3600.0 / default_parameters().period_seconds()).round() as u64;
    assert_eq!(output.phase.map(|phase| phase.cycle), Some(periods));
    let again = engine.step(Duration::ZERO);
    assert!(within_limits(&again.legs));
}
