//! What the screen shows about the gamepad: connection, calibration, the deadman, stick tilt (raw and
//! calibrated) and the hip corrections they produce.

use protocol::HipCorrection;

/// A stick is "centred" when every calibrated axis is within this of zero. Arming with a stick held off
/// centre would apply a correction at once, so the UI asks first.
pub const PAD_CENTRED_TOLERANCE: f32 = 0.1;

/// One value per stick axis. X is to the right and Y is forward, both −1..1 once calibrated.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[allow(missing_docs)]
pub struct PadAxes<T> {
    pub left_x: T,
    pub left_y: T,
    pub right_x: T,
    pub right_y: T,
}

/// One stick axis, for walking through [`PadAxes`] by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[allow(missing_docs)]
pub enum PadAxis {
    LeftX,
    LeftY,
    RightX,
    RightY,
}

impl PadAxis {
    /// The four axes, in calibration order.
    pub const ALL: [PadAxis; 4] = [PadAxis::LeftX, PadAxis::LeftY, PadAxis::RightX, PadAxis::RightY];

    /// A name for the operator.
    pub fn label(self) -> &'static str {
        match self {
            PadAxis::LeftX => "left stick X (left hip roll)",
            PadAxis::LeftY => "left stick Y (left hip pitch)",
            PadAxis::RightX => "right stick X (right hip roll)",
            PadAxis::RightY => "right stick Y (right hip pitch)",
        }
    }

    /// Position in [`PadAxis::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }
}

impl<T: Copy> PadAxes<T> {
    /// The value of one axis.
    pub fn get(&self, axis: PadAxis) -> T {
        match axis {
            PadAxis::LeftX => self.left_x,
            PadAxis::LeftY => self.left_y,
            PadAxis::RightX => self.right_x,
            PadAxis::RightY => self.right_y,
        }
    }

    /// Set one axis.
    pub fn set(&mut self, axis: PadAxis, value: T) {
        match axis {
            PadAxis::LeftX => self.left_x = value,
            PadAxis::LeftY => self.left_y = value,
            PadAxis::RightX => self.right_x = value,
            PadAxis::RightY => self.right_y = value,
        }
    }
}

/// Whether a pad is plugged in.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum PadConnection {
    /// No pad: corrections are zero.
    #[default]
    Disconnected,
    /// A pad is connected.
    Connected {
        /// The name gilrs reports.
        name: String,
    },
}

/// The hold-to-enable button.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Deadman {
    /// Released: corrections are forced to zero.
    #[default]
    Released,
    /// Held: stick tilt becomes corrections.
    Held,
}

/// The gamepad as the runtime last saw it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PadStatus {
    /// Connected or not.
    pub connection: PadConnection,
    /// Whether a calibration is loaded for this pad (nothing is sent from an uncalibrated pad).
    pub calibrated: bool,
    /// The deadman button.
    pub deadman: Deadman,
    /// Calibrated tilt, −1..1 (zero when disconnected or uncalibrated).
    pub tilt: PadAxes<f32>,
    /// Raw axis values as gilrs reports them, for the calibration wizard.
    pub raw: PadAxes<f32>,
    /// The hip corrections currently applied, rad.
    pub correction: HipCorrection,
}

impl PadStatus {
    /// Whether every calibrated axis is within [`PAD_CENTRED_TOLERANCE`] of zero. A non-finite tilt counts
    /// as off centre, so a broken reading asks for confirmation rather than passing silently.
    pub fn is_centred(&self) -> bool {
        PadAxis::ALL
            .iter()
            .all(|axis| self.tilt.get(*axis).abs() <= PAD_CENTRED_TOLERANCE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centred_only_when_every_axis_is_near_zero() {
        let mut pad = PadStatus::default();
        assert!(pad.is_centred());
        pad.tilt.right_y = 0.3;
        assert!(!pad.is_centred());
        pad.tilt.right_y = -0.05;
        assert!(pad.is_centred());
        pad.tilt.left_x = f32::NAN;
        assert!(!pad.is_centred());
    }

    #[test]
    fn axes_get_and_set_by_name() {
        let mut axes = PadAxes::default();
        for (index, axis) in PadAxis::ALL.iter().enumerate() {
            axes.set(*axis, index as f32);
        }
        assert_eq!(axes.right_x, 2.0);
        assert_eq!(axes.get(PadAxis::RightY), 3.0);
    }
}
