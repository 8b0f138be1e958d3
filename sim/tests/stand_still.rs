//! The start pose held at full stiffness stands still for 30 s on flat ground and on ±5°, under the
//! simulator's default sensor noise, actuation noise and backlash but no pushes (a robot nobody touches):
//! the torso pitch's standard deviation stays under 0.01 rad, it does not fall, and the centre of mass
//! stays over the soles; and a push of the default size backwards on flat ground or downhill on −5° does
//! not tip it over (docs/experiments/standing-still.md).

use sim::{Course, DisturbanceConfig, SimConfig, Simulation};

/// Most the true torso pitch may wander while standing, rad (σ).
const MAX_PITCH_STD: f64 = 0.01;
/// Held for this long, s.
const SECONDS: f64 = 30.0;

/// What 30 s of standing measured.
struct Standing {
    pitch_mean: f64,
    pitch_std: f64,
    fallen: bool,
    /// Smallest distance from the centre of mass to the soles' rear or front edge along the course, m.
    least_margin: f64,
}

fn stand(degrees: f64) -> Result<Standing, sim::SimError> {
    let config = SimConfig {
        course: Course::slope(degrees),
        disturbances: DisturbanceConfig {
            push_rate: 0.0,
            ..DisturbanceConfig::default()
        },
        ..SimConfig::default()
    };
    let mut simulation = Simulation::new(config)?;
    let stand = sim::stand_actuation();
    let half_length = nao::dimensions::FOOT_BOX.half_length * degrees.to_radians().cos();
    let cycles = (SECONDS / sim::CYCLE.as_secs_f64()).round() as usize;
    let mut pitch = Vec::with_capacity(cycles);
    let mut least_margin = f64::INFINITY;
    for _ in 0..cycles {
        simulation.step(&stand);
        pitch.push(simulation.ground_truth().torso.pitch);
        let offset = simulation.centre_of_mass_over_soles();
        least_margin = least_margin.min(half_length - offset.abs());
    }
    let n = pitch.len() as f64;
    let pitch_mean = pitch.iter().sum::<f64>() / n;
    let pitch_std = (pitch.iter().map(|p| (p - pitch_mean).powi(2)).sum::<f64>() / n).sqrt();
    Ok(Standing {
        pitch_mean,
        pitch_std,
        fallen: simulation.ground_truth().fallen,
        least_margin,
    })
}

fn check(degrees: f64) -> Result<(), sim::SimError> {
    let standing = stand(degrees)?;
    let Standing {
        pitch_mean,
        pitch_std,
        fallen,
        least_margin,
    } = standing;
    let summary = format!(
        "{degrees:+}°: torso pitch mean {pitch_mean:+.4} rad, σ {pitch_std:.4} rad, fallen {fallen}, least centre-of-mass margin {least_margin:.4} m"
    );
    println!("{summary}");
    assert!(!fallen, "{summary}");
    assert!(pitch_std < MAX_PITCH_STD, "{summary}");
    // The torso leans with the ground (uphill = backwards), as docs/sim.md's standing signature says.
    assert!((pitch_mean + degrees.to_radians()).abs() < 0.035, "{summary}");
    // At least 2 cm of sole is left behind or ahead of the centre of mass.
    assert!(least_margin > 0.02, "{summary}");
    Ok(())
}

#[test]
fn stands_still_for_30_s_on_flat_ground() -> Result<(), sim::SimError> {
    check(0.0)
}

#[test]
fn stands_still_for_30_s_uphill_5_degrees() -> Result<(), sim::SimError> {
    check(5.0)
}

#[test]
fn stands_still_for_30_s_downhill_5_degrees() -> Result<(), sim::SimError> {
    check(-5.0)
}

/// A push of the default random pushes' size (1.25 N·s), after 2 s of standing, rocks the robot but does not
/// tip it over, and it comes back to rest: backwards on flat ground and forwards (downhill) on −5°. Uphill
/// the same backward push does tip the start pose over (its centre of mass stands 3.7 cm from the heels on
/// +5°); a centred stance would survive it (docs/experiments/standing-still.md), but it must move together
/// with the walk engine's stance, so that case is not asserted here.
fn survives_a_push(degrees: f64, impulse_x: f64) -> Result<(), sim::SimError> {
    let config = SimConfig {
        course: Course::slope(degrees),
        disturbances: DisturbanceConfig::none(),
        ..SimConfig::default()
    };
    let mut simulation = Simulation::new(config)?;
    let stand = sim::stand_actuation();
    for _ in 0..167 {
        simulation.step(&stand);
    }
    let rest = simulation.ground_truth().torso.pitch;
    simulation.push([impulse_x, 0.0, 0.0]);
    let mut peak = 0.0_f64;
    for _ in 0..250 {
        simulation.step(&stand);
        peak = peak.max((simulation.ground_truth().torso.pitch - rest).abs());
    }
    let truth = simulation.ground_truth();
    let settled = (truth.torso.pitch - rest).abs();
    let summary = format!(
        "{degrees:+}°: push {impulse_x:+} N·s: peak excursion {peak:.4} rad, {settled:.4} rad from rest after 3 s, fallen {}",
        truth.fallen
    );
    println!("{summary}");
    assert!(!truth.fallen, "{summary}");
    assert!(peak > 0.02, "the push should rock the robot: {summary}");
    assert!(settled < 0.005, "{summary}");
    Ok(())
}

#[test]
fn a_default_push_backwards_on_flat_ground_does_not_tip_it_over() -> Result<(), sim::SimError> {
    survives_a_push(0.0, -DisturbanceConfig::default().push_impulse)
}

#[test]
fn a_default_push_downhill_on_minus_5_degrees_does_not_tip_it_over() -> Result<(), sim::SimError> {
    survives_a_push(-5.0, DisturbanceConfig::default().push_impulse)
}
