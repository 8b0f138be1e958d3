//! Building an axis calibration from what a wizard measured: the stick at rest, then swept to its limits.
//!
//! Both the terminal wizard (`station pad calibrate`) and the UI's wizard feed raw values into an
//! [`AxisMeasurement`] and call [`AxisMeasurement::finish`], so the two cannot disagree on the rules.

use super::axis::AxisCalibration;

/// The smallest distance from the centre each extreme must reach (in raw units of a driver that reports
/// −1..1) for the sweep to count: a stick that barely moved would give a uselessly steep calibration.
pub const MINIMUM_SWEEP: f32 = 0.3;

/// Why a measurement gave no calibration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MeasureError {
    /// No rest values were recorded.
    #[error("axis `{axis}`: no values recorded at rest")]
    NoRest {
        /// The axis.
        axis: String,
    },
    /// The sweep did not get far enough from the centre on one side.
    #[error(
        "axis `{axis}`: the sweep reached only {reached} from the centre {centre} on the {side} side, at least {MINIMUM_SWEEP} is needed"
    )]
    ShortSweep {
        /// The axis.
        axis: String,
        /// The rest centre.
        centre: f32,
        /// How far it got.
        reached: f32,
        /// `negative` or `positive`.
        side: &'static str,
    },
    /// The result broke a calibration rule.
    #[error("axis `{axis}`: field `{field}` {problem}")]
    Invalid {
        /// The axis.
        axis: String,
        /// The field.
        field: String,
        /// The problem.
        problem: String,
    },
}

/// Raw values of one axis seen during a wizard, non-finite ones dropped.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AxisMeasurement {
    rest_sum: f64,
    rest_count: u32,
    minimum: Option<f32>,
    maximum: Option<f32>,
}

impl AxisMeasurement {
    /// An empty measurement.
    pub fn new() -> Self {
        Self::default()
    }

    /// A value seen while the stick was left alone.
    pub fn observe_rest(&mut self, raw: f32) {
        if raw.is_finite() {
            self.rest_sum += f64::from(raw);
            self.rest_count += 1;
        }
    }

    /// A value seen while the stick was swept around its limits.
    pub fn observe_sweep(&mut self, raw: f32) {
        if raw.is_finite() {
            self.minimum = Some(self.minimum.map_or(raw, |low| low.min(raw)));
            self.maximum = Some(self.maximum.map_or(raw, |high| high.max(raw)));
        }
    }

    /// The calibration, with the default deadband and expo, or why there is none. `axis` names the axis in
    /// errors.
    pub fn finish(&self, axis: &str) -> Result<AxisCalibration, MeasureError> {
        if self.rest_count == 0 {
            return Err(MeasureError::NoRest { axis: axis.into() });
        }
        let centre = (self.rest_sum / f64::from(self.rest_count)) as f32;
        let minimum = self.minimum.unwrap_or(centre);
        let maximum = self.maximum.unwrap_or(centre);
        for (reached, side) in [(centre - minimum, "negative"), (maximum - centre, "positive")] {
            if reached < MINIMUM_SWEEP {
                return Err(MeasureError::ShortSweep {
                    axis: axis.into(),
                    centre,
                    reached,
                    side,
                });
            }
        }
        let calibration = AxisCalibration::from_measurements(centre, minimum, maximum);
        calibration
            .validate()
            .map_err(|(field, problem)| MeasureError::Invalid {
                axis: axis.into(),
                field,
                problem,
            })?;
        Ok(calibration)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rest_and_sweep_give_a_calibration() {
        let mut measurement = AxisMeasurement::new();
        for raw in [0.03, 0.05, 0.04, f32::NAN] {
            measurement.observe_rest(raw);
        }
        for raw in [0.0, -0.95, 0.5, 0.97, f32::INFINITY] {
            measurement.observe_sweep(raw);
        }
        let calibration = measurement.finish("left_roll").unwrap();
        assert!((calibration.centre - 0.04).abs() < 1e-6);
        assert_eq!((calibration.minimum, calibration.maximum), (-0.95, 0.97));
        assert_eq!(calibration.apply(0.97), Ok(1.0));
    }

    #[test]
    fn a_missing_rest_or_short_sweep_is_named() {
        assert!(matches!(
            AxisMeasurement::new().finish("x"),
            Err(MeasureError::NoRest { .. })
        ));
        let mut measurement = AxisMeasurement::new();
        measurement.observe_rest(0.0);
        measurement.observe_sweep(-0.9);
        measurement.observe_sweep(0.1);
        let message = measurement.finish("right_pitch").unwrap_err().to_string();
        assert!(
            message.contains("right_pitch") && message.contains("positive"),
            "{message}"
        );
    }
}
