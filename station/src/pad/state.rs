//! The pure pad state machine: pad events in, the latest calibrated [`PadSample`] out.
//!
//! The gilrs thread only translates gilrs events into [`PadEvent`]s and feeds them here, so hot-plug,
//! disconnect, calibration and bad values are all tested without a device.

use std::time::Duration;

use calibration::pad::{AxisValueError, PadCalibration, PadCalibrations};
use control::demonstrator::HandleTilts;

use super::buttons::{PadButton, PadButtons, StickAxis};
use control::pad::{PadProblems, PadSample};

/// How long after a pad connects its axis values are ignored: pads report extreme values while they
/// enumerate, and a stick must never jump the robot on hot-plug.
pub const SETTLING_TIME: Duration = Duration::from_millis(250);

/// Something a pad did. `pad` is the driver's identifier for the controller, stable while it is connected.
#[derive(Debug, Clone, PartialEq)]
pub enum PadEvent {
    /// A controller appeared.
    Connected {
        /// Driver identifier.
        pad: usize,
        /// Controller UUID, the key of its calibration.
        uuid: String,
        /// Name the driver reports.
        name: String,
    },
    /// A controller went away.
    Disconnected {
        /// Driver identifier.
        pad: usize,
    },
    /// A stick axis moved; `value` is the driver's raw value.
    Axis {
        /// Driver identifier.
        pad: usize,
        /// Which axis.
        axis: StickAxis,
        /// Raw value.
        value: f32,
    },
    /// A button was pressed or released.
    Button {
        /// Driver identifier.
        pad: usize,
        /// Which button.
        button: PadButton,
        /// Pressed (true) or released.
        pressed: bool,
    },
}

#[derive(Debug, Clone, PartialEq)]
struct ConnectedPad {
    pad: usize,
    uuid: String,
    name: String,
    connected_at: Duration,
}

/// The latest state of the active pad.
#[derive(Debug, Clone, PartialEq)]
pub struct PadState {
    buttons: PadButtons,
    calibrations: PadCalibrations,
    connected: Vec<ConnectedPad>,
    handles: HandleTilts,
    raw: HandleTilts,
    deadman_held: bool,
    drive_held: bool,
    emergency_stop: bool,
    updated: Duration,
    problems: PadProblems,
}

impl PadState {
    /// No pad yet, with these button roles and the known calibrations.
    pub fn new(buttons: PadButtons, calibrations: PadCalibrations) -> Self {
        PadState {
            buttons,
            calibrations,
            connected: Vec::new(),
            handles: HandleTilts::default(),
            raw: HandleTilts::default(),
            deadman_held: false,
            drive_held: false,
            emergency_stop: false,
            updated: Duration::ZERO,
            problems: PadProblems::default(),
        }
    }

    /// The pad whose input is used: the first connected pad that has a calibration, else the first one.
    fn active(&self) -> Option<&ConnectedPad> {
        self.connected
            .iter()
            .find(|pad| self.calibrations.get(&pad.uuid).is_some())
            .or(self.connected.first())
    }

    fn active_calibration(&self) -> Option<&PadCalibration> {
        self.active().and_then(|pad| self.calibrations.get(&pad.uuid))
    }

    /// The UUID and name of the active pad, if any.
    pub fn active_pad(&self) -> Option<(&str, &str)> {
        self.active().map(|pad| (pad.uuid.as_str(), pad.name.as_str()))
    }

    /// Replace the calibrations (after a wizard saved a new one).
    pub fn set_calibrations(&mut self, calibrations: PadCalibrations) {
        self.calibrations = calibrations;
        self.handles = HandleTilts::default();
    }

    /// Mark the state as current at `now` without any event, so consumers can tell a live pad thread from
    /// a dead one.
    pub fn touch(&mut self, now: Duration) {
        self.updated = now;
    }

    /// Whether the active pad is still settling after connecting.
    pub fn settling(&self, now: Duration) -> bool {
        self.active()
            .is_some_and(|pad| now.saturating_sub(pad.connected_at) < SETTLING_TIME)
    }

    /// Apply one event at station time `now`.
    pub fn handle(&mut self, now: Duration, event: PadEvent) {
        self.updated = now;
        let previous = self.active().map(|pad| pad.pad);
        match event {
            PadEvent::Connected { pad, uuid, name } => {
                self.connected.retain(|known| known.pad != pad);
                self.connected.push(ConnectedPad {
                    pad,
                    uuid,
                    name,
                    connected_at: now,
                });
            }
            PadEvent::Disconnected { pad } => self.connected.retain(|known| known.pad != pad),
            PadEvent::Axis { pad, axis, value } => {
                if previous == Some(pad) {
                    self.axis(now, axis, value);
                }
            }
            PadEvent::Button { pad, button, pressed } => self.button(pad, previous, button, pressed),
        }
        if self.active().map(|pad| pad.pad) != previous {
            // A different pad (or none) is now in charge: nothing it did before counts.
            self.handles = HandleTilts::default();
            self.raw = HandleTilts::default();
            self.deadman_held = false;
            self.drive_held = false;
        }
    }

    fn button(&mut self, pad: usize, active: Option<usize>, button: PadButton, pressed: bool) {
        // Any connected pad may stop the robot; only the active pad may enable corrections.
        if button == self.buttons.emergency_stop && pressed && self.connected.iter().any(|p| p.pad == pad) {
            self.emergency_stop = true;
        }
        if button == self.buttons.deadman && active == Some(pad) {
            self.deadman_held = pressed;
        }
        if button == self.buttons.drive && active == Some(pad) {
            self.drive_held = pressed;
        }
    }

    fn axis(&mut self, now: Duration, axis: StickAxis, value: f32) {
        if value.is_finite() {
            let raw = match axis {
                StickAxis::LeftRoll => &mut self.raw.left.roll,
                StickAxis::LeftPitch => &mut self.raw.left.pitch,
                StickAxis::RightRoll => &mut self.raw.right.roll,
                StickAxis::RightPitch => &mut self.raw.right.pitch,
            };
            *raw = value;
        }
        if self.settling(now) {
            self.problems.settling += 1;
            return;
        }
        let Some(calibration) = self.active_calibration() else {
            return;
        };
        let axes = &calibration.axes;
        let axis_calibration = match axis {
            StickAxis::LeftRoll => &axes.left_roll,
            StickAxis::LeftPitch => &axes.left_pitch,
            StickAxis::RightRoll => &axes.right_roll,
            StickAxis::RightPitch => &axes.right_pitch,
        };
        match axis_calibration.apply(value) {
            Ok(shaped) => {
                let slot = match axis {
                    StickAxis::LeftRoll => &mut self.handles.left.roll,
                    StickAxis::LeftPitch => &mut self.handles.left.pitch,
                    StickAxis::RightRoll => &mut self.handles.right.roll,
                    StickAxis::RightPitch => &mut self.handles.right.pitch,
                };
                *slot = shaped;
            }
            Err(error) => {
                match error {
                    AxisValueError::NotFinite(_) => self.problems.not_finite += 1,
                    AxisValueError::OutOfRange { .. } => self.problems.out_of_range += 1,
                }
                self.problems.last = Some(format!("{axis}: {error}"));
            }
        }
    }

    /// Clear the latched emergency stop.
    pub fn reset_emergency_stop(&mut self) {
        self.emergency_stop = false;
    }

    /// Values refused so far.
    pub fn problems(&self) -> &PadProblems {
        &self.problems
    }

    /// The latest sample.
    pub fn sample(&self) -> PadSample {
        let connected = !self.connected.is_empty();
        let calibrated = self.active_calibration().is_some();
        PadSample {
            time: self.updated,
            handles: if calibrated {
                self.handles
            } else {
                HandleTilts::default()
            },
            raw: self.raw,
            deadman_held: connected && self.deadman_held,
            drive_held: connected && self.drive_held,
            emergency_stop: self.emergency_stop,
            connected,
            calibrated,
        }
    }
}
