//! A robot's IMU calibration file (`imu_calibration.json`): the offsets measured while it stood still on
//! a level floor (`station calibrate-imu`), which the station takes out of the readings before terrain
//! recognition. There is no shipped default: every robot has its own, and a station without one
//! recognises the raw readings.

use control::imu_calibration::ImuCalibration;
use serde::{Deserialize, Serialize};

use crate::file::Versioned;

/// The file name the station looks for in the user's calibration directory.
pub const FILE_NAME: &str = "imu_calibration.json";

/// The content of an IMU calibration file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImuCalibrationFile {
    /// The offsets.
    pub calibration: ImuCalibration,
    /// What they were measured from (the log, and the robot if the log named it).
    pub measured_from: String,
}

impl Versioned for ImuCalibrationFile {
    const KIND: &'static str = "imu_calibration";
    const VERSION: u32 = 1;

    fn validate(&self) -> Result<(), (String, String)> {
        self.calibration.validate().map_err(|error| match error {
            control::imu_calibration::ImuCalibrationError::OutOfRange { field, value, limit } => (
                format!("calibration.{field}"),
                format!("is {value}, expected a finite value within ±{limit}"),
            ),
            other => ("calibration".to_owned(), other.to_string()),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::file;
    use std::path::Path;

    #[test]
    fn a_file_round_trips_and_a_bad_offset_is_named() {
        let mut content = ImuCalibrationFile {
            calibration: ImuCalibration::default(),
            measured_from: "stand.mcap".into(),
        };
        content.calibration.accelerometer_offset.y = 0.12;
        let bytes = file::to_bytes(&content).unwrap();
        let path = Path::new("imu_calibration.json");
        assert_eq!(file::parse::<ImuCalibrationFile>(path, &bytes).unwrap(), content);
        let text = String::from_utf8(bytes).unwrap().replace("0.12", "3.5");
        let error = file::parse::<ImuCalibrationFile>(path, text.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("imu_calibration.json") && error.contains("calibration.accelerometer_offset.y"),
            "{error}"
        );
    }
}
