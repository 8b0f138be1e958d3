//! The gamepad calibration wizard as a pure state machine. For each stick axis in turn it measures the
//! centre (stick at rest) and the range (stick moved to both ends), then lets the operator set deadband,
//! expo and reverse; at the end it hands back a [`PadCalibration`]. Raw values come in as observations,
//! keys as key presses, so the whole procedure replays from a log.

use super::action::{AxisCalibration, PadCalibration};
use super::keys::{Key, KeyPress};
use super::pad_status::{PadAxes, PadAxis};

/// How far from the centre the stick must travel each way before the range is accepted.
pub const MINIMUM_TRAVEL: f32 = 0.2;

const DEFAULT_DEADBAND_HUNDREDTHS: u8 = 5;
const MAXIMUM_DEADBAND_HUNDREDTHS: u8 = 50;
const DEFAULT_EXPO_TWENTIETHS: u8 = 6;
const MAXIMUM_EXPO_TWENTIETHS: u8 = 20;

/// Which part of an axis is being calibrated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WizardStep {
    /// Leave the stick at rest; the mean is the centre.
    Centre,
    /// Move the stick to both ends; the extremes are the range.
    Range,
    /// Choose the deadband with ←/→.
    Deadband,
    /// Choose the expo with ←/→.
    Expo,
    /// Choose whether the axis is inverted with ←/→.
    Reverse,
}

/// What a key did to the wizard.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WizardOutcome {
    /// Still running.
    Continue,
    /// The operator left without a result.
    Cancelled,
    /// Every axis is done.
    Finished(PadCalibration),
}

/// The wizard's progress.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationWizard {
    axis: PadAxis,
    step: WizardStep,
    centre_sum: f64,
    centre_samples: u32,
    minimum: f32,
    maximum: f32,
    deadband_hundredths: u8,
    expo_twentieths: u8,
    reverse: bool,
    latest_raw: Option<f32>,
    done: PadAxes<AxisCalibration>,
    hint: Option<&'static str>,
}

impl Default for CalibrationWizard {
    fn default() -> Self {
        Self::new()
    }
}

impl CalibrationWizard {
    /// Start at the first axis's centre.
    pub fn new() -> Self {
        CalibrationWizard {
            axis: PadAxis::ALL[0],
            step: WizardStep::Centre,
            centre_sum: 0.0,
            centre_samples: 0,
            minimum: 0.0,
            maximum: 0.0,
            deadband_hundredths: DEFAULT_DEADBAND_HUNDREDTHS,
            expo_twentieths: DEFAULT_EXPO_TWENTIETHS,
            reverse: false,
            latest_raw: None,
            done: PadAxes::default(),
            hint: None,
        }
    }

    /// The axis being calibrated.
    pub fn axis(&self) -> PadAxis {
        self.axis
    }

    /// The step within the axis.
    pub fn step(&self) -> WizardStep {
        self.step
    }

    /// The newest raw value of the current axis.
    pub fn latest_raw(&self) -> Option<f32> {
        self.latest_raw
    }

    /// What has been measured or chosen so far for the current axis.
    pub fn current(&self) -> AxisCalibration {
        AxisCalibration {
            centre: self.centre(),
            minimum: self.minimum,
            maximum: self.maximum,
            deadband: f32::from(self.deadband_hundredths) / 100.0,
            expo: f32::from(self.expo_twentieths) / 20.0,
            reverse: self.reverse,
        }
    }

    /// How many rest samples the centre is averaged over.
    pub fn centre_samples(&self) -> u32 {
        self.centre_samples
    }

    /// A correction for the operator after a refused step, e.g. "move the stick to both ends".
    pub fn hint(&self) -> Option<&'static str> {
        self.hint
    }

    fn centre(&self) -> f32 {
        if self.centre_samples == 0 {
            return 0.0;
        }
        (self.centre_sum / f64::from(self.centre_samples)) as f32
    }

    /// Take in the pad's raw axes. Non-finite values are ignored.
    pub fn observe(&mut self, raw: &PadAxes<f32>) {
        let value = raw.get(self.axis);
        if !value.is_finite() {
            return;
        }
        self.latest_raw = Some(value);
        match self.step {
            WizardStep::Centre => {
                self.centre_sum += f64::from(value);
                self.centre_samples = self.centre_samples.saturating_add(1);
            }
            WizardStep::Range => {
                self.minimum = self.minimum.min(value);
                self.maximum = self.maximum.max(value);
            }
            WizardStep::Deadband | WizardStep::Expo | WizardStep::Reverse => {}
        }
    }

    /// React to a key: Enter accepts the step, ←/→ adjust, Esc cancels.
    pub fn key(&mut self, press: KeyPress) -> WizardOutcome {
        if press.control {
            return WizardOutcome::Continue;
        }
        match press.key {
            Key::Escape => WizardOutcome::Cancelled,
            Key::Enter => self.accept(),
            Key::Left => {
                self.adjust(false);
                WizardOutcome::Continue
            }
            Key::Right => {
                self.adjust(true);
                WizardOutcome::Continue
            }
            _ => WizardOutcome::Continue,
        }
    }

    fn adjust(&mut self, up: bool) {
        let step = |value: u8, maximum: u8| {
            if up {
                value.saturating_add(1).min(maximum)
            } else {
                value.saturating_sub(1)
            }
        };
        match self.step {
            WizardStep::Deadband => {
                self.deadband_hundredths = step(self.deadband_hundredths, MAXIMUM_DEADBAND_HUNDREDTHS)
            }
            WizardStep::Expo => self.expo_twentieths = step(self.expo_twentieths, MAXIMUM_EXPO_TWENTIETHS),
            WizardStep::Reverse => self.reverse = !self.reverse,
            WizardStep::Centre | WizardStep::Range => {}
        }
    }

    fn accept(&mut self) -> WizardOutcome {
        self.hint = None;
        match self.step {
            WizardStep::Centre => {
                if self.centre_samples == 0 {
                    self.hint = Some("no pad readings yet: is the pad connected?");
                    return WizardOutcome::Continue;
                }
                let centre = self.centre();
                self.minimum = centre;
                self.maximum = centre;
                self.step = WizardStep::Range;
            }
            WizardStep::Range => {
                let centre = self.centre();
                if self.maximum - centre < MINIMUM_TRAVEL || centre - self.minimum < MINIMUM_TRAVEL {
                    self.hint = Some("move the stick fully to both ends first");
                    return WizardOutcome::Continue;
                }
                self.step = WizardStep::Deadband;
            }
            WizardStep::Deadband => self.step = WizardStep::Expo,
            WizardStep::Expo => self.step = WizardStep::Reverse,
            WizardStep::Reverse => {
                self.done.set(self.axis, self.current());
                let next = PadAxis::ALL.get(self.axis.index() + 1).copied();
                let Some(next) = next else {
                    return WizardOutcome::Finished(PadCalibration { axes: self.done });
                };
                *self = CalibrationWizard {
                    axis: next,
                    done: self.done,
                    ..CalibrationWizard::new()
                };
            }
        }
        WizardOutcome::Continue
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ENTER: KeyPress = KeyPress::plain(Key::Enter);
    const RIGHT: KeyPress = KeyPress::plain(Key::Right);
    const LEFT: KeyPress = KeyPress::plain(Key::Left);

    fn axes(value: f32) -> PadAxes<f32> {
        PadAxes {
            left_x: value,
            left_y: value,
            right_x: value,
            right_y: value,
        }
    }

    /// Calibrate one axis with the stick resting at `centre` and swept over `minimum..maximum`.
    fn calibrate_axis(
        wizard: &mut CalibrationWizard,
        centre: f32,
        minimum: f32,
        maximum: f32,
    ) -> WizardOutcome {
        wizard.observe(&axes(centre));
        wizard.observe(&axes(centre));
        assert_eq!(wizard.key(ENTER), WizardOutcome::Continue);
        assert_eq!(wizard.step(), WizardStep::Range);
        for value in [minimum, centre, maximum] {
            wizard.observe(&axes(value));
        }
        assert_eq!(wizard.key(ENTER), WizardOutcome::Continue);
        assert_eq!(wizard.key(RIGHT), WizardOutcome::Continue); // deadband 0.06
        assert_eq!(wizard.key(ENTER), WizardOutcome::Continue);
        assert_eq!(wizard.key(LEFT), WizardOutcome::Continue); // expo 0.25
        assert_eq!(wizard.key(ENTER), WizardOutcome::Continue);
        wizard.key(RIGHT); // reverse
        wizard.key(ENTER)
    }

    #[test]
    fn walks_every_axis_and_returns_what_was_measured() {
        let mut wizard = CalibrationWizard::new();
        for (index, axis) in PadAxis::ALL.iter().enumerate() {
            assert_eq!(wizard.axis(), *axis);
            let outcome = calibrate_axis(&mut wizard, 0.02, -0.9, 0.95);
            if index < 3 {
                assert_eq!(outcome, WizardOutcome::Continue);
            } else {
                let WizardOutcome::Finished(calibration) = outcome else {
                    panic!("expected a finished calibration, got {outcome:?}");
                };
                let axis = calibration.axes.right_y;
                assert!((axis.centre - 0.02).abs() < 1e-6);
                assert_eq!((axis.minimum, axis.maximum), (-0.9, 0.95));
                assert!((axis.deadband - 0.06).abs() < 1e-6);
                assert!((axis.expo - 0.25).abs() < 1e-6);
                assert!(axis.reverse);
                assert_eq!(calibration.axes.left_x, axis);
            }
        }
    }

    #[test]
    fn refuses_steps_without_evidence() {
        let mut wizard = CalibrationWizard::new();
        assert_eq!(wizard.key(ENTER), WizardOutcome::Continue);
        assert_eq!(wizard.step(), WizardStep::Centre);
        assert!(wizard.hint().is_some());
        wizard.observe(&axes(0.0));
        wizard.key(ENTER);
        wizard.observe(&axes(0.1));
        wizard.observe(&axes(f32::NAN));
        assert_eq!(wizard.key(ENTER), WizardOutcome::Continue);
        assert_eq!(wizard.step(), WizardStep::Range);
        assert_eq!(wizard.hint(), Some("move the stick fully to both ends first"));
    }

    #[test]
    fn adjustments_stay_in_range_and_escape_cancels() {
        let mut wizard = CalibrationWizard::new();
        wizard.observe(&axes(0.0));
        wizard.key(ENTER);
        wizard.observe(&axes(-1.0));
        wizard.observe(&axes(1.0));
        wizard.key(ENTER);
        for _ in 0..100 {
            wizard.key(LEFT);
        }
        assert_eq!(wizard.current().deadband, 0.0);
        for _ in 0..100 {
            wizard.key(RIGHT);
        }
        assert_eq!(wizard.current().deadband, 0.5);
        assert_eq!(wizard.key(KeyPress::plain(Key::Escape)), WizardOutcome::Cancelled);
    }
}
