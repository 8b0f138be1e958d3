//! The IMU calibration of a simulated robot: the robot of a seed stands still on a level floor, and
//! its own frames give its offsets ([`control::imu_calibration`]), as a real robot is calibrated in the
//! lab before it walks on unknown ground.
//!
//! A seed is one robot: the simulator draws the IMU's offsets from the seed's own random stream, so the
//! same seed has the same IMU on every course. The stand runs on a level floor without pushes (a calm
//! lab) with the run's sensor noise; nothing here reads the simulator's truth, only the frames.

use std::time::Duration;

use control::imu_calibration::{ImuCalibration, ImuCalibrationMeasurement};
use control::station::{OperatorEvent, StationConfig};
use robot::executor::ExecutorConfig;

use super::{Lockstep, LockstepConfig};

/// How long the robot settles in its stand before frames count.
pub const SETTLE: Duration = Duration::from_secs(2);
/// How long the frames are averaged after that.
pub const MEASURE: Duration = Duration::from_secs(2);

/// The offsets of robot `seed`, measured standing on a level floor.
pub fn calibrate_on_level_floor(
    seed: u64,
    station: &StationConfig,
    executor: &ExecutorConfig,
) -> Result<ImuCalibration, Box<dyn std::error::Error + Send + Sync>> {
    let mut station = station.clone();
    station.terrain = None;
    station.imu_calibration = None;
    let mut config = LockstepConfig::with_simulator(sim::Course::flat(), seed, station)
        .with_disturbances(sim::DisturbanceConfig::none());
    config.executor = *executor;
    let mut lockstep = Lockstep::new(config)?;
    // Only frames after SETTLE are fed, so the measurement adds no settling time of its own.
    let mut measurement = ImuCalibrationMeasurement::with_settle(0);
    while lockstep.now() < SETTLE + MEASURE {
        let now = lockstep.now();
        let events: &[OperatorEvent] = if now.is_zero() { &[OperatorEvent::Arm] } else { &[] };
        let report = lockstep.cycle(events, None);
        if now >= SETTLE {
            measurement.add(report.frame);
        }
    }
    measurement
        .finish()
        .map_err(|error| format!("robot of seed {seed}, standing on a level floor: {error}").into())
}

/// `station` with the simulated robot of `seed` calibrated (replacing any file's calibration, which
/// belongs to a real robot), for the loopback sessions that build their station without a lockstep.
pub fn calibrated_for_simulator(
    mut station: StationConfig,
    seed: u64,
) -> Result<StationConfig, Box<dyn std::error::Error + Send + Sync>> {
    station.imu_calibration = Some(calibrate_on_level_floor(
        seed,
        &station,
        &ExecutorConfig::default(),
    )?);
    Ok(station)
}

impl LockstepConfig {
    /// This configuration with its simulated robot calibrated on a level floor first (the seed's robot,
    /// with this executor), as every batch tool walks it.
    pub fn with_imu_calibrated(mut self) -> Result<LockstepConfig, Box<dyn std::error::Error + Send + Sync>> {
        self.station.imu_calibration = Some(calibrate_on_level_floor(
            self.sim.seed,
            &self.station,
            &self.executor,
        )?);
        Ok(self)
    }
}
