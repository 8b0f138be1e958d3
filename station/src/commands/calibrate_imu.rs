//! `station calibrate-imu`: a robot's IMU offsets from a log of it standing still on a level floor,
//! written as its `imu_calibration.json` (docs/calibration.md, "IMU calibration").
//!
//! Record the robot standing (armed, not walking) on a floor known to be level for a few seconds, with
//! the operator UI or `station run`; this command reads the log's sensor frames, keeps those standing
//! still on both feet, and writes the offsets. Terrain recognition takes them out of the readings.

use std::path::PathBuf;
use std::process::ExitCode;

use calibration::imu::{FILE_NAME, ImuCalibrationFile};
use clap::Args;
use control::imu_calibration::ImuCalibrationMeasurement;
use protocol::SensorFrame;
use session::topics::Topics;

use super::CommandResult;

/// Arguments of `station calibrate-imu`.
#[derive(Debug, Args)]
pub struct CalibrateImuArgs {
    /// The log of the robot standing still on a level floor.
    #[arg(long, value_name = "MCAP")]
    pub log: PathBuf,
    /// Where to write the calibration (default: `imu_calibration.json` in the user's calibration
    /// directory, where every session finds it).
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// Run `station calibrate-imu`.
pub fn run(args: CalibrateImuArgs) -> CommandResult {
    let out =
        match args.out.clone().or_else(|| {
            session::setup::user_calibration_directory().map(|directory| directory.join(FILE_NAME))
        }) {
            Some(path) => path,
            None => return Err("no configuration directory on this system: pass --out FILE".into()),
        };
    let topic = Topics::default().sensors;
    let mut index = logs::reader::LogIndex::open(&args.log)?;
    let mut measurement = ImuCalibrationMeasurement::new();
    for message in index.replay() {
        let message = message?;
        if *message.topic == *topic.name() {
            let frame: SensorFrame = message.decode()?;
            measurement.add(&frame);
        }
    }
    let calibration = measurement
        .finish()
        .map_err(|error| format!("{}: {error}", args.log.display()))?;
    let file = ImuCalibrationFile {
        calibration,
        measured_from: args.log.display().to_string(),
    };
    calibration::file::save(&out, &file)?;
    let (a, angles) = (calibration.accelerometer_offset, calibration.angle_offset);
    println!(
        "wrote {}: accelerometer offset ({:+.3}, {:+.3}, {:+.3}) m/s², angle offset roll {:+.2}° pitch {:+.2}°, \
         from {} standing frames",
        out.display(),
        a.x,
        a.y,
        a.z,
        f64::from(angles.roll).to_degrees(),
        f64::from(angles.pitch).to_degrees(),
        calibration.frames
    );
    Ok(ExitCode::SUCCESS)
}
