//! The gamepad in a live session: the gilrs thread (or no pad, with the reason), the pure
//! [`PadCorrector`], and the rules that turn its output into the core's demonstration input.
//!
//! - A connected, calibrated pad with the deadman held gives its correction (faded in by the corrector).
//! - Releasing the deadman sends zeros for [`ZERO_TAIL`], so the robot's correction goes to zero at once
//!   rather than when the last one expires; after that nothing is sent and the agent holds zero.
//! - A pad that disconnects gives zero at once, and zeros keep being sent until a pad is back.
//! - An uncalibrated pad sends nothing; a session without any pad sends nothing.
//! - The pad's emergency-stop button latches: the core gets one emergency stop, and the latch stays until
//!   the operator disarms (which is also what clears the robot's latch).
//! - While the calibration wizard runs, nothing is sent from the pad.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use calibration::file;
use calibration::pad::{PadAxes as StoredAxes, PadCalibration as StoredCalibration, PadCalibrations};
use control::demonstrator::HandleTilts;
use protocol::HipCorrection;

use crate::pad::{
    GilrsPad, NoPad, PadButtons, PadCorrector, PadMapping, PadOutput, PadSample, PadSource,
    default_calibration_path, load_calibrations,
};
use crate::ui::action::{AxisCalibration as WizardAxis, PadCalibration as WizardCalibration};
use crate::ui::pad_status::{Deadman, PadAxes, PadConnection, PadStatus};

/// After the deadman is released, zeros are sent for this long.
pub const ZERO_TAIL: Duration = Duration::from_millis(300);

/// The pad's contribution to one control step.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PadStep {
    /// The sample the step used.
    pub sample: PadSample,
    /// The demonstration correction for the core, if any is to be sent.
    pub demonstration: Option<HipCorrection>,
    /// The pad's emergency stop was pressed since the last step.
    pub emergency_stop: bool,
}

/// The live pad and its corrector.
pub struct LivePad {
    gilrs: Option<GilrsPad>,
    none: NoPad,
    corrector: PadCorrector,
    calibration_path: Option<PathBuf>,
    calibrating: bool,
    was_connected: bool,
    zeros_until: Option<Duration>,
    emergency_stop_reported: bool,
    last: PadStep,
}

impl LivePad {
    /// Start the gilrs thread, with times measured from `epoch` (the control loop's clock). Returns the
    /// pad and what to tell the operator: no pad layer, or a calibration file that could not be read.
    pub fn start(epoch: Instant) -> (LivePad, Vec<String>) {
        let mut notices = Vec::new();
        let calibration_path = default_calibration_path();
        let calibrations = match &calibration_path {
            Some(path) => {
                let (calibrations, problem) = load_calibrations(path);
                notices.extend(problem.map(|problem| format!("pad calibration: {problem}")));
                calibrations
            }
            None => PadCalibrations::default(),
        };
        let (gilrs, none) = match GilrsPad::start(PadButtons::default(), calibrations, epoch) {
            Ok(pad) => (Some(pad), NoPad::default()),
            Err(error) => {
                notices.push(format!("{error}; working on without a gamepad"));
                (None, NoPad { reason: error.reason })
            }
        };
        let pad = LivePad {
            gilrs,
            none,
            corrector: PadCorrector::new(PadMapping::default()),
            calibration_path,
            calibrating: false,
            was_connected: false,
            zeros_until: None,
            emergency_stop_reported: false,
            last: PadStep::default(),
        };
        (pad, notices)
    }

    fn source(&mut self) -> &mut dyn PadSource {
        match self.gilrs.as_mut() {
            Some(pad) => pad,
            None => &mut self.none,
        }
    }

    /// The pad's part of the step at `now`.
    pub fn step(&mut self, now: Duration) -> PadStep {
        let sample = self.source().sample(now, None);
        let output = self.corrector.step(now, &sample);
        let mut step = PadStep {
            sample,
            ..PadStep::default()
        };
        match output {
            PadOutput::EmergencyStop => {
                step.emergency_stop = !self.emergency_stop_reported;
                self.emergency_stop_reported = true;
                self.zeros_until = None;
            }
            PadOutput::Silent => self.zeros_until = None,
            PadOutput::Correction(correction) => {
                step.demonstration = self.demonstration(now, &sample, correction);
            }
        }
        self.was_connected |= sample.connected;
        self.last = step;
        step
    }

    fn demonstration(
        &mut self,
        now: Duration,
        sample: &PadSample,
        correction: HipCorrection,
    ) -> Option<HipCorrection> {
        if self.calibrating {
            return None;
        }
        if sample.connected && sample.deadman_held {
            self.zeros_until = Some(now + ZERO_TAIL);
            return Some(correction);
        }
        if !sample.connected && self.was_connected {
            return Some(HipCorrection::default());
        }
        match self.zeros_until {
            Some(until) if now < until => Some(HipCorrection::default()),
            _ => {
                self.zeros_until = None;
                None
            }
        }
    }

    /// The operator disarmed, which clears the robot's emergency stop: clear the pad's latch too.
    pub fn reset_emergency_stop(&mut self) {
        self.source().reset_emergency_stop();
        self.corrector.reset_emergency_stop();
        self.emergency_stop_reported = false;
    }

    /// The wizard opened or closed: no corrections while it measures the sticks.
    pub fn set_calibrating(&mut self, calibrating: bool) {
        self.calibrating = calibrating;
    }

    /// The wizard finished: store its calibration for the active pad and use it at once.
    pub fn save_calibration(&mut self, measured: &WizardCalibration) -> Result<String, String> {
        self.calibrating = false;
        let pad = self
            .gilrs
            .as_ref()
            .ok_or("no gamepad layer, nothing to calibrate")?;
        let (uuid, name) = pad
            .active_pad()
            .ok_or("no pad connected; calibration not saved")?;
        let path = self
            .calibration_path
            .clone()
            .ok_or("no configuration directory for the pad calibration file")?;
        let (mut store, _problem) = load_calibrations(&path);
        let axes = &measured.axes;
        store.insert(
            uuid,
            StoredCalibration {
                name: name.clone(),
                axes: StoredAxes {
                    left_roll: stored_axis(&axes.left_x),
                    left_pitch: stored_axis(&axes.left_y),
                    right_roll: stored_axis(&axes.right_x),
                    right_pitch: stored_axis(&axes.right_y),
                },
            },
        );
        file::save(&path, &store).map_err(|error| error.to_string())?;
        pad.set_calibrations(store);
        Ok(format!("calibration of {name} saved to {}", path.display()))
    }

    /// What the screen shows about the pad, from the last step.
    pub fn status(&self) -> PadStatus {
        let sample = &self.last.sample;
        let connection = match self.gilrs.as_ref().and_then(GilrsPad::active_pad) {
            Some((_, name)) if sample.connected => PadConnection::Connected { name },
            _ => PadConnection::Disconnected,
        };
        PadStatus {
            connection,
            calibrated: sample.calibrated,
            deadman: if sample.deadman_held {
                Deadman::Held
            } else {
                Deadman::Released
            },
            tilt: axes_of(&sample.handles),
            raw: axes_of(&sample.raw),
            correction: self.last.demonstration.unwrap_or_default(),
        }
    }

    /// A one-line description for the event log.
    pub fn describe(&self) -> String {
        match &self.gilrs {
            Some(pad) => pad.describe(),
            None => self.none.describe(),
        }
    }
}

fn axes_of(handles: &HandleTilts) -> PadAxes<f32> {
    PadAxes {
        left_x: handles.left.roll,
        left_y: handles.left.pitch,
        right_x: handles.right.roll,
        right_y: handles.right.pitch,
    }
}

fn stored_axis(measured: &WizardAxis) -> calibration::pad::AxisCalibration {
    calibration::pad::AxisCalibration {
        centre: measured.centre,
        minimum: measured.minimum,
        maximum: measured.maximum,
        deadband: measured.deadband,
        expo: measured.expo,
        reverse: measured.reverse,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pad_without_device() -> LivePad {
        LivePad {
            gilrs: None,
            none: NoPad {
                reason: "test".into(),
            },
            corrector: PadCorrector::new(PadMapping::default()),
            calibration_path: None,
            calibrating: false,
            was_connected: false,
            zeros_until: None,
            emergency_stop_reported: false,
            last: PadStep::default(),
        }
    }

    fn sample(now_ms: u64, connected: bool, deadman: bool) -> PadSample {
        let mut sample = PadSample {
            time: Duration::from_millis(now_ms),
            connected,
            calibrated: true,
            deadman_held: connected && deadman,
            ..PadSample::default()
        };
        sample.handles.left.pitch = 0.5;
        sample
    }

    fn correction(pad: &mut LivePad, now_ms: u64, connected: bool, deadman: bool) -> Option<HipCorrection> {
        let now = Duration::from_millis(now_ms);
        let sample = sample(now_ms, connected, deadman);
        match pad.corrector.step(now, &sample) {
            PadOutput::Correction(correction) => {
                let demonstration = pad.demonstration(now, &sample, correction);
                pad.was_connected |= connected;
                demonstration
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn no_pad_sends_nothing() {
        let mut pad = pad_without_device();
        let step = pad.step(Duration::from_millis(12));
        assert_eq!(step.demonstration, None);
        assert!(!step.emergency_stop);
        assert!(pad.describe().contains("no gamepad"));
    }

    #[test]
    fn the_deadman_passes_corrections_and_its_release_sends_zeros_for_a_moment() {
        let mut pad = pad_without_device();
        assert_eq!(correction(&mut pad, 0, true, false), None);
        let held = correction(&mut pad, 1_000, true, true).expect("held");
        let later = correction(&mut pad, 1_300, true, true).expect("held");
        assert!(
            later.left_pitch < 0.0 && later.left_pitch <= held.left_pitch,
            "{later:?}"
        );
        assert_eq!(
            correction(&mut pad, 1_400, true, false),
            Some(HipCorrection::default())
        );
        assert_eq!(correction(&mut pad, 1_400 + 400, true, false), None);
    }

    #[test]
    fn a_disconnect_gives_zeros_until_the_pad_is_back_and_the_wizard_silences_it() {
        let mut pad = pad_without_device();
        correction(&mut pad, 0, true, true);
        for now_ms in [100, 1_000, 60_000] {
            assert_eq!(
                correction(&mut pad, now_ms, false, false),
                Some(HipCorrection::default())
            );
        }
        pad.set_calibrating(true);
        assert_eq!(correction(&mut pad, 61_000, true, true), None);
    }
}
