//! One axis's calibration and the shaping it applies.

use serde::{Deserialize, Serialize};

/// Deadband a wizard proposes when the operator does not choose one: 5 % of the range.
pub const DEFAULT_DEADBAND: f32 = 0.05;

/// Expo a wizard proposes: a little softening near the centre for fine corrections.
pub const DEFAULT_EXPO: f32 = 0.3;

/// How far beyond the calibrated range a raw value may go (as a fraction of that side's range) before it is
/// treated as a fault rather than a stick pushed a little harder than during calibration.
const RANGE_TOLERANCE: f32 = 0.25;

/// The calibration of one axis, in the pad driver's raw units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisCalibration {
    /// Raw value at rest.
    pub centre: f32,
    /// Raw value at full deflection in the negative direction.
    pub minimum: f32,
    /// Raw value at full deflection in the positive direction.
    pub maximum: f32,
    /// Normalised values smaller than this are zero, 0..0.5.
    pub deadband: f32,
    /// Expo e in `y = e·x³ + (1−e)·x`, 0..1.
    pub expo: f32,
    /// Flip the sign (for a stick whose "forward" reads negative).
    pub reverse: bool,
}

/// Why a raw value was not used.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum AxisValueError {
    /// NaN or infinite.
    #[error("axis value {0} is not finite")]
    NotFinite(f32),
    /// Far outside the calibrated range: a hot-plug glitch or a broken sensor.
    #[error("axis value {value} is outside the calibrated range {minimum}..{maximum}")]
    OutOfRange {
        /// The raw value.
        value: f32,
        /// Calibrated minimum.
        minimum: f32,
        /// Calibrated maximum.
        maximum: f32,
    },
}

impl AxisCalibration {
    /// The calibration a wizard makes from what it measured: the rest value and the two extremes, with the
    /// default deadband and expo and no reversal.
    pub fn from_measurements(centre: f32, minimum: f32, maximum: f32) -> Self {
        AxisCalibration {
            centre,
            minimum,
            maximum,
            deadband: DEFAULT_DEADBAND,
            expo: DEFAULT_EXPO,
            reverse: false,
        }
    }

    /// The identity calibration for a driver that already reports −1..1 around 0.
    pub fn identity() -> Self {
        AxisCalibration {
            centre: 0.0,
            minimum: -1.0,
            maximum: 1.0,
            deadband: 0.0,
            expo: 0.0,
            reverse: false,
        }
    }

    /// Check the fields; returns the field name and the problem.
    pub fn validate(&self) -> Result<(), (String, String)> {
        let fields = [
            ("centre", self.centre),
            ("minimum", self.minimum),
            ("maximum", self.maximum),
            ("deadband", self.deadband),
            ("expo", self.expo),
        ];
        for (field, value) in fields {
            if !value.is_finite() {
                return Err((field.into(), format!("is {value}, it must be finite")));
            }
        }
        if !(self.minimum < self.centre && self.centre < self.maximum) {
            return Err((
                "centre".into(),
                format!(
                    "is {}, it must lie strictly between minimum {} and maximum {}",
                    self.centre, self.minimum, self.maximum
                ),
            ));
        }
        if !(0.0..0.5).contains(&self.deadband) {
            return Err((
                "deadband".into(),
                format!("is {}, it must be in 0..0.5", self.deadband),
            ));
        }
        if !(0.0..=1.0).contains(&self.expo) {
            return Err(("expo".into(), format!("is {}, it must be in 0..=1", self.expo)));
        }
        Ok(())
    }

    /// The shaped value in −1..1 for a raw reading.
    pub fn apply(&self, raw: f32) -> Result<f32, AxisValueError> {
        if !raw.is_finite() {
            return Err(AxisValueError::NotFinite(raw));
        }
        let (below, above) = (self.centre - self.minimum, self.maximum - self.centre);
        let too_low = raw < self.minimum - RANGE_TOLERANCE * below;
        let too_high = raw > self.maximum + RANGE_TOLERANCE * above;
        if too_low || too_high {
            return Err(AxisValueError::OutOfRange {
                value: raw,
                minimum: self.minimum,
                maximum: self.maximum,
            });
        }
        let normalised = if raw >= self.centre {
            (raw - self.centre) / above
        } else {
            (raw - self.centre) / below
        };
        let normalised = normalised.clamp(-1.0, 1.0);
        let magnitude = normalised.abs();
        let outside = if magnitude <= self.deadband {
            0.0
        } else {
            (magnitude - self.deadband) / (1.0 - self.deadband)
        };
        let shaped = self.expo * outside.powi(3) + (1.0 - self.expo) * outside;
        let signed = shaped.copysign(normalised);
        let value = if self.reverse { -signed } else { signed };
        // A zero from the deadband keeps a positive sign so downstream comparisons see exactly 0.0.
        Ok(if value == 0.0 { 0.0 } else { value })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalises_each_side_and_applies_deadband_expo_and_reverse() {
        let axis = AxisCalibration {
            centre: 0.1,
            minimum: -0.9,
            maximum: 0.6,
            deadband: 0.1,
            expo: 0.5,
            reverse: false,
        };
        assert_eq!(axis.validate(), Ok(()));
        assert_eq!(axis.apply(0.1), Ok(0.0));
        assert_eq!(axis.apply(0.6), Ok(1.0));
        assert_eq!(axis.apply(-0.9), Ok(-1.0));
        assert_eq!(axis.apply(0.12), Ok(0.0));
        // Halfway up the positive side: x = (0.5 − 0.1) / 0.9, y = 0.5·x³ + 0.5·x.
        let x: f32 = 0.4 / 0.9;
        let expected = 0.5 * x.powi(3) + 0.5 * x;
        assert!((axis.apply(0.35).unwrap() - expected).abs() < 1e-5);
        let reversed = AxisCalibration {
            reverse: true,
            ..axis
        };
        assert!((reversed.apply(0.35).unwrap() + expected).abs() < 1e-5);
        // Slightly past the calibrated maximum saturates; far past is a fault.
        assert_eq!(axis.apply(0.65), Ok(1.0));
        assert!(matches!(axis.apply(2.0), Err(AxisValueError::OutOfRange { .. })));
        assert!(matches!(axis.apply(f32::NAN), Err(AxisValueError::NotFinite(_))));
    }

    #[test]
    fn output_is_continuous_at_the_deadband_edge() {
        let axis = AxisCalibration::from_measurements(0.0, -1.0, 1.0);
        let just_inside = axis.apply(DEFAULT_DEADBAND).unwrap();
        let just_outside = axis.apply(DEFAULT_DEADBAND + 1e-4).unwrap();
        assert_eq!(just_inside, 0.0);
        assert!(just_outside > 0.0 && just_outside < 1e-3);
    }

    #[test]
    fn refuses_inconsistent_calibrations() {
        let centre_outside = AxisCalibration::from_measurements(1.5, -1.0, 1.0);
        assert!(
            centre_outside
                .validate()
                .unwrap_err()
                .1
                .contains("strictly between")
        );
        let wide_deadband = AxisCalibration {
            deadband: 0.7,
            ..AxisCalibration::identity()
        };
        assert_eq!(wide_deadband.validate().unwrap_err().0, "deadband");
        let nan = AxisCalibration {
            expo: f32::NAN,
            ..AxisCalibration::identity()
        };
        assert_eq!(nan.validate().unwrap_err().0, "expo");
    }
}
