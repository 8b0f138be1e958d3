//! The get-up motions in the simulator with the robot core in the loop (harness in `getup/harness.rs`),
//! one try from each side (a few seconds each in a debug build). From the front the motion stands the
//! robot up (10 of 10 laid down and 10 of 10 pushed over, docs/experiments/getup.md); from the back it
//! does not yet (0 of 10), so that test asserts what the back motion does and what the robot core must
//! do when the torso does not follow: the side is chosen from the IMU, the motion sits the torso up, and
//! it stops at a checkpoint (never runs on to the stand) with the robot lying relaxed 2 s later. The
//! 10-try figures: `cargo run -p sim --release --example getup`.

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
fn a_get_up_the_torso_does_not_follow_stops_at_a_checkpoint_and_the_robot_lies_relaxed() {
    let outcome = run(1, Lying::Laid(StartPose::LyingBack), GetUpConfig::default()).expect("simulator");
    assert_eq!(outcome.refused, None);
    assert_eq!(
        outcome.side,
        Some(protocol::LyingSide::Back),
        "the side comes from the IMU"
    );
    let tilt = tilt_after(&outcome, "sit up on the arms");
    assert!(tilt < 0.4, "true tilt {tilt:.2} rad after sitting up");
    // Not up: stopped by a checkpoint, never finished into a stand it cannot hold.
    assert_eq!(outcome.finished, None, "{outcome:?}");
    assert!(outcome.aborted.is_some(), "{outcome:?}");
    assert!(!outcome.stood(), "{outcome:?}");
    assert!(outcome.final_tilt > 1.2, "lying at the end, {outcome:?}");
    assert_eq!(outcome.final_stiffness, 0.0, "relaxed at the end");
}
