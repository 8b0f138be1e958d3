//! Foot placement from the pad (issue 24): while the operator holds the foot button (default R1/RB,
//! besides the deadman), the left stick places the next swing foot instead of bending the left hip.
//!
//! Stick forward puts the foot down further forward, stick right further right, a full deflection being
//! the protocol's bound (`protocol::placement`: 4 cm forward or back, 3 cm sideways). The left hip gets
//! no correction from the stick meanwhile, so one stick never does two things; the right stick keeps
//! correcting the right hip. The station sends the placement beside the hip correction
//! (`Station::set_demonstrated_placement`), so it is recorded at the same 50 Hz. This is the pure
//! mapping; the pad thread reports the button.

use control::demonstrator::HandleTilts;
use protocol::FootPlacement;
use protocol::placement::{MAXIMUM_FORWARD_PLACEMENT, MAXIMUM_SIDEWAYS_PLACEMENT};

use super::PadButton;

/// Which button turns the left stick into foot placement.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FootPadMapping {
    /// The button to hold (with the deadman).
    pub button: PadButton,
}

impl Default for FootPadMapping {
    fn default() -> Self {
        FootPadMapping {
            button: PadButton::RightTrigger,
        }
    }
}

impl FootPadMapping {
    /// Split calibrated handle tilts into what corrects the hips and the foot placement, given whether
    /// the foot button is held. Without it the tilts pass unchanged and no placement is asked.
    pub fn split(
        &self,
        handles: HandleTilts,
        foot_button_held: bool,
    ) -> (HandleTilts, Option<FootPlacement>) {
        if !foot_button_held {
            return (handles, None);
        }
        let unit = |value: f32| {
            if value.is_finite() {
                value.clamp(-1.0, 1.0)
            } else {
                0.0
            }
        };
        let placement = FootPlacement {
            forward: unit(handles.left.pitch) * MAXIMUM_FORWARD_PLACEMENT,
            // Handle roll is positive to the right; the placement's lateral axis is positive to the left.
            left: -unit(handles.left.roll) * MAXIMUM_SIDEWAYS_PLACEMENT,
        };
        let mut hips = handles;
        hips.left = Default::default();
        (hips, Some(placement))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use control::demonstrator::HandleTilt;

    #[test]
    fn the_held_button_turns_the_left_stick_into_a_placement() {
        let handles = HandleTilts {
            left: HandleTilt {
                roll: 0.5,
                pitch: -1.0,
            },
            right: HandleTilt {
                roll: 0.2,
                pitch: 0.3,
            },
        };
        let mapping = FootPadMapping::default();
        assert_eq!(mapping.split(handles, false), (handles, None));
        let (hips, placement) = mapping.split(handles, true);
        let placement = placement.unwrap();
        assert!((placement.forward + MAXIMUM_FORWARD_PLACEMENT).abs() < 1e-6);
        assert!((placement.left + 0.5 * MAXIMUM_SIDEWAYS_PLACEMENT).abs() < 1e-6);
        assert_eq!(hips.left, HandleTilt::default());
        assert_eq!(hips.right, handles.right);
    }
}
