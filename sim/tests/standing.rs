//! Standing, slopes, pushes, reset and determinism of the simulated NAO, with numeric bounds.

use sim::{Course, DisturbanceConfig, NoiseConfig, SimConfig, Simulation};

fn quiet(course: Course) -> SimConfig {
    SimConfig {
        course,
        disturbances: DisturbanceConfig::none(),
        ..SimConfig::default()
    }
}

/// Stand for `seconds`, returning the mean AccX and AngY over the second half.
fn stand(simulation: &mut Simulation, seconds: f64) -> (f64, f64) {
    let stand = sim::stand_actuation();
    let cycles = (seconds / 0.012).round() as usize;
    let (mut acc_x, mut ang_y, mut count) = (0.0, 0.0, 0.0);
    for cycle in 0..cycles {
        let sensors = simulation.step(&stand);
        if cycle >= cycles / 2 {
            acc_x += f64::from(sensors.imu.accelerometer.x);
            ang_y += f64::from(sensors.imu.angles.pitch);
            count += 1.0;
        }
    }
    (acc_x / count, ang_y / count)
}

#[test]
fn stands_still_on_flat_for_ten_seconds() -> Result<(), sim::SimError> {
    let mut simulation = Simulation::new(quiet(Course::flat()))?;
    let start = simulation.ground_truth();
    let (acc_x, ang_y) = stand(&mut simulation, 10.0);
    let end = simulation.ground_truth();
    assert!(!end.fallen);
    assert!(
        (end.torso_height - start.torso_height).abs() < 0.01,
        "height {start:?} -> {end:?}"
    );
    let drift = (end.torso.position[0] - start.torso.position[0])
        .hypot(end.torso.position[1] - start.torso.position[1]);
    assert!(drift < 0.01, "feet crept {drift} m");
    assert!(
        end.torso.yaw.abs() < 2.0_f64.to_radians(),
        "turned {} rad",
        end.torso.yaw
    );
    assert!(end.torso.pitch.abs() < 2.0_f64.to_radians() && end.torso.roll.abs() < 1.0_f64.to_radians());
    // Noisy, biased sensors: bias bound 0.2 m/s² plus a small lean.
    assert!(acc_x.abs() < 0.5, "AccX {acc_x}");
    assert!(ang_y.abs() < 3.0_f64.to_radians(), "AngY {ang_y}");
    Ok(())
}

#[test]
fn slope_signature_follows_the_slope() -> Result<(), sim::SimError> {
    for degrees in [4.0_f64, -4.0, 5.0, -5.0] {
        let config = SimConfig {
            noise: NoiseConfig::none(),
            ..quiet(Course::slope(degrees))
        };
        let mut simulation = Simulation::new(config)?;
        let (acc_x, ang_y) = stand(&mut simulation, 3.0);
        let truth = simulation.ground_truth();
        assert!(!truth.fallen, "fell on {degrees}°");
        let alpha = degrees.to_radians();
        // Uphill (ground rising ahead) leans the torso back: AngY ≈ −α and LoLA's AccX ≈ −g·sin α.
        assert!(
            (ang_y + alpha).abs() < 2.0_f64.to_radians(),
            "{degrees}°: AngY {ang_y} rad"
        );
        let expected = -9.81 * alpha.sin();
        assert!(
            (acc_x - expected).abs() < 0.35,
            "{degrees}°: AccX {acc_x}, expected about {expected}"
        );
        assert!(ang_y.signum() == -degrees.signum() && acc_x.signum() == -degrees.signum());
    }
    Ok(())
}

#[test]
fn a_hard_push_topples_it_and_a_soft_one_does_not() -> Result<(), sim::SimError> {
    let stand = sim::stand_actuation();
    let mut simulation = Simulation::new(quiet(Course::flat()))?;
    for _ in 0..40 {
        simulation.step(&stand);
    }
    simulation.push([0.3, 0.0, 0.0]);
    for _ in 0..250 {
        simulation.step(&stand);
    }
    assert!(
        !simulation.ground_truth().fallen,
        "0.3 N·s should not topple a standing NAO"
    );

    simulation.reset();
    assert_eq!(simulation.ground_truth().time, std::time::Duration::ZERO);
    for _ in 0..40 {
        simulation.step(&stand);
    }
    simulation.push([4.0, 0.0, 0.0]);
    for _ in 0..250 {
        simulation.step(&stand);
    }
    let truth = simulation.ground_truth();
    assert!(truth.fallen, "4 N·s forward should topple it: {truth:?}");
    assert!(truth.torso.pitch > 0.5, "it should fall forwards: {truth:?}");

    simulation.reset();
    let fresh = simulation.ground_truth();
    assert!(!fresh.fallen);
    assert!((fresh.torso_height - 0.317).abs() < 0.01, "{fresh:?}");
    Ok(())
}

#[test]
fn same_seed_same_stream_bit_for_bit() -> Result<(), sim::SimError> {
    let run = |seed: u64| -> Result<Vec<protocol::BodySensors>, sim::SimError> {
        let config = SimConfig {
            seed,
            disturbances: DisturbanceConfig {
                push_rate: 2.0,
                push_impulse: 0.5,
                ..DisturbanceConfig::default()
            },
            ..SimConfig::default()
        };
        let mut simulation = Simulation::new(config)?;
        let mut command = sim::stand_actuation();
        let mut stream = Vec::new();
        for cycle in 0..150 {
            command.position.legs.left.hip_roll = 0.05 * (cycle as f32 * 0.1).sin();
            stream.push(simulation.step(&command));
        }
        Ok(stream)
    };
    let first = run(11)?;
    let second = run(11)?;
    let other = run(12)?;
    let bits = |stream: &[protocol::BodySensors]| -> Vec<u32> {
        stream
            .iter()
            .flat_map(|s| {
                let mut values = s.imu.accelerometer.to_array().to_vec();
                values.extend(s.imu.gyroscope.to_array());
                values.extend([s.imu.angles.roll, s.imu.angles.pitch]);
                values.extend(s.position.to_lola_array());
                values.extend(s.fsr.to_array());
                values.into_iter().map(f32::to_bits).collect::<Vec<_>>()
            })
            .collect()
    };
    assert_eq!(bits(&first), bits(&second));
    assert_ne!(bits(&first), bits(&other));
    Ok(())
}

#[test]
fn sensor_frame_encodes_to_896_bytes_and_nan_commands_are_harmless() -> Result<(), Box<dyn std::error::Error>>
{
    let mut simulation = Simulation::new(SimConfig::default())?;
    let mut command = sim::stand_actuation();
    command.position.legs.left.knee_pitch = f32::NAN;
    command.stiffness.legs.right.hip_pitch = f32::INFINITY;
    let mut sensors = simulation.step(&command);
    for _ in 0..20 {
        sensors = simulation.step(&command);
    }
    assert!(sensors.imu.is_finite());
    assert!(sensors.position.to_lola_array().iter().all(|v| v.is_finite()));
    let frame = protocol::lola::encode_sensor_message(&sensors, &sim::robot_config())?;
    assert_eq!(frame.len(), 896);
    let total = sensors.fsr.left.total() + sensors.fsr.right.total();
    assert!((total - 5.3).abs() < 0.6, "FSR total {total} kg");
    Ok(())
}
