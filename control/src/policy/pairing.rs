//! Which sensor each hip joint's learned correction is looked up from.
//!
//! The paper's Fig. 7 shows two pairings: accelerometer X against the left-side roll correction, and
//! accelerometer Y against the right-side pitch correction. [`paper_pairing`] extends that symmetrically to
//! all four joints (X drives both rolls, Y both pitches) and is the default. Physically, on this robot's
//! torso frame, X specific force follows torso *pitch* (≈ g·sin pitch) and Y follows *roll*; the paper's
//! pairing works because a walking NAO's roll and pitch sway are coupled through the gait. [`tilt_pairing`]
//! is the physically matched alternative (Y drives the rolls, X the pitches), for when a demonstrator
//! corrects each axis from the same axis of tilt. [`angle_pairing`] indexes the tables by the fused torso
//! angles instead (roll → rolls, pitch → pitches, binned over ±[`ANGLE_RANGE`]): in this project's
//! simulator the walk's own accelerations (±2.5 m/s² along X at the 0.5 s half cycle) swamp the tilt's share
//! of the specific force (g·0.02 rad ≈ 0.2 m/s²), so an accelerometer-indexed table cannot see the tilt the
//! demonstrator answers (docs/experiments/learned-policy-pairing.md).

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

/// The range the angle pairing bins over, ± rad: beyond 0.5 rad (29°) of torso tilt the walk has fallen.
pub const ANGLE_RANGE: f32 = 0.5;

/// The fused torso angles as inputs: roll → both hip rolls, pitch → both hip pitches. Learn it with the
/// range ±[`ANGLE_RANGE`] rad (the accelerometer's ±2 g would put every sample in a handful of bins).
pub fn angle_pairing() -> SensorPairing {
    HipTerms {
        left_roll: PolicyInput::TorsoRoll,
        left_pitch: PolicyInput::TorsoPitch,
        right_roll: PolicyInput::TorsoRoll,
        right_pitch: PolicyInput::TorsoPitch,
    }
}
