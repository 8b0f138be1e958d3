//! A pad's four axis calibrations, and the file that keeps every known pad by controller UUID.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::axis::AxisCalibration;
use crate::file::Versioned;

/// The four axes that carry corrections. Left stick = left handle, right stick = right handle; the sideways
/// axis is roll, the forward/back axis is pitch.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PadAxes {
    /// Left stick, sideways: left hip roll.
    pub left_roll: AxisCalibration,
    /// Left stick, forward/back: left hip pitch.
    pub left_pitch: AxisCalibration,
    /// Right stick, sideways: right hip roll.
    pub right_roll: AxisCalibration,
    /// Right stick, forward/back: right hip pitch.
    pub right_pitch: AxisCalibration,
}

impl PadAxes {
    /// The axes with their names, for validation messages and wizards.
    pub fn named(&self) -> [(&'static str, &AxisCalibration); 4] {
        [
            ("left_roll", &self.left_roll),
            ("left_pitch", &self.left_pitch),
            ("right_roll", &self.right_roll),
            ("right_pitch", &self.right_pitch),
        ]
    }
}

/// One controller's calibration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PadCalibration {
    /// The controller's name as the driver reports it, for the operator's benefit.
    pub name: String,
    /// The four correction axes.
    pub axes: PadAxes,
}

/// Every calibrated controller, keyed by its UUID (gilrs' `Gamepad::uuid`, printed as hex).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PadCalibrations {
    /// Calibration per controller UUID.
    pub pads: BTreeMap<String, PadCalibration>,
}

impl PadCalibrations {
    /// The calibration for a controller, if it has one.
    pub fn get(&self, uuid: &str) -> Option<&PadCalibration> {
        self.pads.get(uuid)
    }

    /// Add or replace a controller's calibration.
    pub fn insert(&mut self, uuid: impl Into<String>, calibration: PadCalibration) {
        self.pads.insert(uuid.into(), calibration);
    }
}

impl Versioned for PadCalibrations {
    const KIND: &'static str = "pad_calibration";
    const VERSION: u32 = 1;

    fn validate(&self) -> Result<(), (String, String)> {
        for (uuid, pad) in &self.pads {
            if uuid.is_empty() {
                return Err(("pads".into(), "has an entry with an empty UUID".into()));
            }
            for (axis, calibration) in pad.axes.named() {
                calibration
                    .validate()
                    .map_err(|(field, problem)| (format!("pads.{uuid}.axes.{axis}.{field}"), problem))?;
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::file;
    use std::path::Path;

    fn example() -> PadCalibrations {
        let axis = AxisCalibration::from_measurements(0.02, -0.97, 0.99);
        let mut store = PadCalibrations::default();
        store.insert(
            "030000004c050000e60c000011810000",
            PadCalibration {
                name: "DualSense Wireless Controller".into(),
                axes: PadAxes {
                    left_roll: axis,
                    left_pitch: axis,
                    right_roll: axis,
                    right_pitch: AxisCalibration {
                        reverse: true,
                        ..axis
                    },
                },
            },
        );
        store
    }

    #[test]
    fn round_trips_through_the_versioned_file() {
        let store = example();
        let bytes = file::to_bytes(&store).unwrap();
        let back: PadCalibrations = file::parse(Path::new("pads.json"), &bytes).unwrap();
        assert_eq!(back, store);
        assert!(back.get("030000004c050000e60c000011810000").is_some());
        assert!(back.get("unknown").is_none());
    }

    #[test]
    fn a_bad_axis_is_named_in_the_error() {
        let mut store = example();
        if let Some(pad) = store.pads.values_mut().next() {
            pad.axes.left_pitch.deadband = 0.9;
        }
        let bytes = file::to_bytes(&store).unwrap();
        let message = file::parse::<PadCalibrations>(Path::new("pads.json"), &bytes)
            .unwrap_err()
            .to_string();
        assert!(message.contains("axes.left_pitch.deadband"), "{message}");
        let wrong = br#"{"kind":"pad_calibration","version":9,"content":{"pads":{}}}"#;
        let message = file::parse::<PadCalibrations>(Path::new("pads.json"), wrong)
            .unwrap_err()
            .to_string();
        assert!(message.contains("version"), "{message}");
    }
}
