//! Which sensor each hip joint's learned correction is looked up from.
//!
//! The paper's Fig. 7 shows two pairings: accelerometer X against the left-side roll correction, and
//! accelerometer Y against the right-side pitch correction. [`paper_pairing`] extends that symmetrically to
//! all four joints (X drives both rolls, Y both pitches) and is the default. Physically, on this robot's
//! torso frame, X specific force follows torso *pitch* (≈ g·sin pitch) and Y follows *roll*; the paper's
//! pairing works because a walking NAO's roll and pitch sway are coupled through the gait. [`tilt_pairing`]
//! is the physically matched alternative (Y drives the rolls, X the pitches), for when a demonstrator
//! corrects each axis from the same axis of tilt.

use protocol::{HipTerms, PolicyInput};

/// The input each hip joint is paired with.
pub type SensorPairing = HipTerms<PolicyInput>;

/// Fig. 7's pairing, extended to four joints: accelerometer X → both hip rolls, Y → both hip pitches.
pub fn paper_pairing() -> SensorPairing {
    HipTerms {
        left_roll: PolicyInput::AccelerometerX,
        left_pitch: PolicyInput::AccelerometerY,
        right_roll: PolicyInput::AccelerometerX,
        right_pitch: PolicyInput::AccelerometerY,
    }
}

/// The physically matched pairing: accelerometer Y (sideways tilt) → both hip rolls, X (forward tilt) →
/// both hip pitches.
pub fn tilt_pairing() -> SensorPairing {
    HipTerms {
        left_roll: PolicyInput::AccelerometerY,
        left_pitch: PolicyInput::AccelerometerX,
        right_roll: PolicyInput::AccelerometerY,
        right_pitch: PolicyInput::AccelerometerX,
    }
}
