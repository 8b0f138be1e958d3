//! The soles' grip (`sim::stiction`): a robot standing still at full stiffness does not turn on its
//! soles. Without the grip rapier's velocity-level friction let the feet creep under the servos' vibration
//! (docs/sim.md, "Contact"); the second half checks that this test would see it.

use sim::{DisturbanceConfig, SimConfig, Simulation};

/// Cycles of the stand pose's own settling left out (2.5 s).
const SETTLE: usize = 208;
/// Cycles measured after it (9.5 s).
const MEASURED: usize = 792;

/// The mean true yaw of both feet over the measured stand, from its first cycle to its last, degrees.
fn feet_yaw_drift(stiction: bool) -> Result<f64, sim::SimError> {
    let config = SimConfig {
        seed: 1,
        disturbances: DisturbanceConfig {
            push_rate: 0.0,
            ..DisturbanceConfig::default()
        },
        stiction,
        ..SimConfig::default()
    };
    let mut simulation = Simulation::new(config)?;
    let stand = sim::stand_actuation();
    let feet_yaw = |simulation: &Simulation| {
        let [left, right] = simulation.foot_poses();
        (left.yaw + right.yaw) / 2.0
    };
    for _ in 0..SETTLE {
        simulation.step(&stand);
    }
    let start = feet_yaw(&simulation);
    for _ in 0..MEASURED {
        simulation.step(&stand);
    }
    assert!(!simulation.ground_truth().fallen);
    Ok((feet_yaw(&simulation) - start).to_degrees())
}

#[test]
fn standing_feet_keep_their_heading_and_creep_without_the_grip() -> Result<(), sim::SimError> {
    let held = feet_yaw_drift(true)?;
    let crept = feet_yaw_drift(false)?;
    println!("feet's yaw drift over 9.5 s standing, seed 1: {held:+.3}° with the grip, {crept:+.3}° without");
    // Measured +0.018° with the grip and +0.207° without (docs/sim.md, "Contact").
    assert!(held.abs() < 0.05, "the feet turned by {held:.3}° with the grip");
    assert!(
        crept.abs() > 0.1,
        "without the grip the feet turned by only {crept:.3}°"
    );
    Ok(())
}
