//! A simulated robot's IMU calibration finds the offsets the simulator drew for it: after the offsets
//! are taken out, its standing readings match those of the same robot drawn with (almost) no offsets.
//! The fused angles carry the gyroscope's bias too (the board's fusion integrates it), so the clean
//! robot has neither.
#![allow(clippy::unwrap_used)] // Test helpers fail the test loudly, like the tests themselves.

use control::imu_calibration::ImuCalibrationMeasurement;
use control::station::OperatorEvent;
use session::lockstep::imu::{MEASURE, SETTLE, calibrate_on_level_floor};
use session::lockstep::{Lockstep, LockstepConfig};
use session::setup::{WalkChoice, station_config};

/// The mean standing accelerometer and fused angles of robot `seed`, with the IMU's offsets as drawn
/// or (`clean`) with their bounds at 1e-9 (the same random draws whatever the bound, as long as it is
/// above zero).
fn standing_means(
    seed: u64,
    clean: bool,
    correct: Option<control::imu_calibration::ImuCalibration>,
) -> [f64; 5] {
    let station = station_config(&WalkChoice::Gait).unwrap();
    let mut config = LockstepConfig::with_simulator(sim::Course::flat(), seed, station)
        .with_disturbances(sim::DisturbanceConfig::none());
    if clean {
        config.sim.noise.accelerometer_bias = 1e-9;
        config.sim.noise.gyroscope_bias = 1e-9;
    }
    let mut lockstep = Lockstep::new(config).unwrap();
    let mut sums = [0.0; 5];
    let mut count = 0.0;
    while lockstep.now() < SETTLE + MEASURE {
        let now = lockstep.now();
        let events: &[OperatorEvent] = if now.is_zero() { &[OperatorEvent::Arm] } else { &[] };
        let report = lockstep.cycle(events, None);
        if now >= SETTLE {
            let imu = correct.map_or(report.frame.imu, |c| c.correct(&report.frame.imu));
            let a = imu.accelerometer;
            for (sum, value) in sums
                .iter_mut()
                .zip([a.x, a.y, a.z, imu.angles.roll, imu.angles.pitch])
            {
                *sum += f64::from(value);
            }
            count += 1.0;
        }
    }
    sums.map(|sum| sum / count)
}

#[test]
fn calibration_takes_out_the_offsets_the_simulator_drew() {
    let station = station_config(&WalkChoice::Gait).unwrap();
    for seed in [3, 11] {
        let calibration = calibrate_on_level_floor(seed, &station, &Default::default()).unwrap();
        let offset = calibration.accelerometer_offset;
        // The default bound is 0.2 m/s² per axis: a robot drawn with offsets has some.
        assert!(
            offset.x.abs().max(offset.y.abs()).max(offset.z.abs()) > 0.02,
            "{calibration:?}"
        );
        let clean = standing_means(seed, true, None);
        let corrected = standing_means(seed, false, Some(calibration));
        let raw = standing_means(seed, false, None);
        println!("seed {seed}: clean {clean:?}\n  corrected {corrected:?}\n  raw {raw:?}");
        for axis in 0..3 {
            assert!(
                (corrected[axis] - clean[axis]).abs() < 0.02,
                "seed {seed} axis {axis}"
            );
        }
        for angle in 3..5 {
            assert!(
                (corrected[angle] - clean[angle]).abs() < 0.002,
                "seed {seed} angle {angle}"
            );
        }
        // And the correction is what made them match.
        let gap = (0..3)
            .map(|axis| (raw[axis] - clean[axis]).abs())
            .fold(0.0, f64::max);
        assert!(gap > 0.02, "seed {seed}: raw readings already matched ({gap})");
    }
}

#[test]
fn a_log_of_the_stand_gives_the_same_offsets_as_the_lockstep_calibration() {
    // What `station calibrate-imu` does with a recorded stand, fed from the same frames.
    let station = station_config(&WalkChoice::Gait).unwrap();
    let config = LockstepConfig::with_simulator(sim::Course::flat(), 3, station.clone())
        .with_disturbances(sim::DisturbanceConfig::none());
    let mut lockstep = Lockstep::new(config).unwrap();
    let mut measurement = ImuCalibrationMeasurement::new();
    while lockstep.now() < SETTLE + MEASURE {
        let events: &[OperatorEvent] = if lockstep.now().is_zero() {
            &[OperatorEvent::Arm]
        } else {
            &[]
        };
        measurement.add(lockstep.cycle(events, None).frame);
    }
    let from_all_frames = measurement.finish().unwrap();
    let lockstep_calibration = calibrate_on_level_floor(3, &station, &Default::default()).unwrap();
    let (a, b) = (
        from_all_frames.accelerometer_offset,
        lockstep_calibration.accelerometer_offset,
    );
    println!("all frames {from_all_frames:?}\nlockstep {lockstep_calibration:?}");
    for (x, y) in [(a.x, b.x), (a.y, b.y), (a.z, b.z)] {
        assert!((x - y).abs() < 0.01, "{a:?} against {b:?}");
    }
}
