//! The get-up motions in the simulator with the robot core in the loop (harness in `getup/harness.rs`),
//! one try from each side (a few seconds each in a debug build): from the front and from the back (a
//! roll onto the front, then the front motion) the motion stands the robot up (docs/experiments/getup.md
//! has the 10-try figures: `cargo run -p sim --release --example getup`). A third try runs a roll that
//! cannot turn the robot over and asserts what the robot core must do then: stop at the lying checkpoint
//! (never run on into the front motion or a stand) with the robot lying relaxed 2 s later.

mod getup;

use getup::harness::{GetUpOutcome, Lying, STANDING_HEIGHT, UPRIGHT_TILT, run};
use robot::executor::getup::GetUpConfig;
use sim::StartPose;

fn tilt_after(outcome: &GetUpOutcome, phase: &str) -> f64 {
    outcome
        .phase_tilts
        .iter()
        .find(|(name, _)| name == phase)
        .map_or(f64::NAN, |(_, tilt)| *tilt)
}

#[test]
fn the_front_get_up_stands_the_robot_up() {
    let outcome = run(1, Lying::Laid(StartPose::LyingFront), GetUpConfig::default()).expect("simulator");
    assert_eq!(outcome.refused, None);
    assert_eq!(
        outcome.side,
        Some(protocol::LyingSide::Front),
        "the side comes from the IMU"
    );
    assert_eq!(outcome.aborted, None, "{outcome:?}");
    // The wide squat on flat feet is where the old table failed (it knelt at 1.35 rad, the feet on
    // their edges): measured 0.80 rad.
    let squat = tilt_after(&outcome, "weight settled on the feet");
    assert!(squat < 0.95, "true tilt {squat:.2} rad in the wide squat");
    assert!(outcome.finished.is_some(), "{outcome:?}");
    // Measured: tilt 0.04 rad and 0.315 m two seconds after the finish.
    assert!(outcome.stood(), "{outcome:?}");
    assert!(outcome.final_tilt < UPRIGHT_TILT && outcome.final_height > STANDING_HEIGHT);
}

#[test]
fn the_back_get_up_rolls_onto_the_front_and_stands_the_robot_up() {
    let outcome = run(1, Lying::Laid(StartPose::LyingBack), GetUpConfig::default()).expect("simulator");
    assert_eq!(outcome.refused, None);
    assert_eq!(
        outcome.side,
        Some(protocol::LyingSide::Back),
        "the side comes from the IMU"
    );
    assert_eq!(outcome.aborted, None, "{outcome:?}");
    // The roll's checkpoint passed on the IMU; the truth agrees that it lay face down: measured 1.52 rad
    // after the roll's last phase, the torso pitched forward.
    let rolled = tilt_after(&outcome, "lying on the front");
    assert!(
        (1.3..1.8).contains(&rolled),
        "true tilt {rolled:.2} rad after the roll"
    );
    // Measured: tilt 0.05 rad and 0.315 m two seconds after the finish (13.4 s after GetUp).
    assert!(outcome.stood(), "{outcome:?}");
    assert!(outcome.final_tilt < UPRIGHT_TILT && outcome.final_height > STANDING_HEIGHT);
}

#[test]
fn a_roll_that_leaves_the_robot_on_its_back_stops_at_the_lying_checkpoint_and_the_robot_lies_relaxed() {
    // The roll without its throw: only its last phase, which lies flat and checks for the front.
    let roll = &robot::executor::getup::keyframes::ROLL;
    let config = GetUpConfig {
        back: &roll[roll.len() - 1..],
        ..GetUpConfig::default()
    };
    let outcome = run(1, Lying::Laid(StartPose::LyingBack), config).expect("simulator");
    assert_eq!(outcome.refused, None);
    assert_eq!(outcome.side, Some(protocol::LyingSide::Back));
    // Not turned over: stopped by the checkpoint, never run on into the front motion or a stand.
    assert_eq!(outcome.finished, None, "{outcome:?}");
    let reason = outcome.aborted.clone().unwrap_or_default();
    assert!(reason.contains("did not turn onto its front"), "{reason}");
    assert!(!outcome.stood(), "{outcome:?}");
    assert!(outcome.final_tilt > 1.2, "lying at the end, {outcome:?}");
    assert_eq!(outcome.final_stiffness, 0.0, "relaxed at the end");
}
