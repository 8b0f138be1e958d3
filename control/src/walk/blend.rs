//! Transition blending: when a program starts, the gap between the last output and the new program's pose
//! is added as an offset that decays smoothly to zero, so no joint jumps while the new program already runs.

use protocol::LegJoints;

/// Fastest average joint speed a blend asks for, rad/s. The smoothstep's peak is 1.5 times this, which at a
/// 12 ms body cycle is under 0.02 rad per cycle.
pub const BLEND_RATE: f64 = 1.0;

/// A decaying offset added to a program's output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blend {
    offset: LegJoints<f64>,
    /// The shared HipYawPitch joint's offset, rad.
    hip_yaw_pitch: f64,
    duration: f64,
    elapsed: f64,
}

/// 3x² − 2x³ on 0..1: starts and ends with zero velocity.
pub fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// The largest absolute value of any joint.
pub fn largest(values: &LegJoints<f64>) -> f64 {
    values
        .to_array()
        .iter()
        .fold(0.0, |largest: f64, value| largest.max(value.abs()))
}

impl Blend {
    /// No offset.
    pub fn none() -> Self {
        Blend {
            offset: LegJoints::splat(0.0),
            hip_yaw_pitch: 0.0,
            duration: 0.0,
            elapsed: 0.0,
        }
    }

    /// Decay `offset` over at least `minimum_duration` seconds, longer if [`BLEND_RATE`] requires.
    pub fn from_offset(offset: LegJoints<f64>, minimum_duration: f64) -> Self {
        Self::with_hip(offset, 0.0, minimum_duration)
    }

    /// The same, with an offset of the shared HipYawPitch joint as well.
    pub fn with_hip(offset: LegJoints<f64>, hip_yaw_pitch: f64, minimum_duration: f64) -> Self {
        let duration = minimum_duration.max(largest(&offset).max(hip_yaw_pitch.abs()) / BLEND_RATE);
        Blend {
            offset,
            hip_yaw_pitch,
            duration,
            elapsed: 0.0,
        }
    }

    /// Let `seconds` pass.
    pub fn advance(&mut self, seconds: f64) {
        self.elapsed = (self.elapsed + seconds).min(self.duration);
    }

    /// The fraction of the offset still applied, 1 at the start and 0 at the end.
    pub fn remaining(&self) -> f64 {
        if self.duration <= 0.0 {
            0.0
        } else {
            1.0 - smoothstep(self.elapsed / self.duration)
        }
    }

    /// `target` plus what is left of the offset.
    pub fn apply(&self, target: LegJoints<f64>) -> LegJoints<f64> {
        let weight = self.remaining();
        target.zip_with(self.offset, |value, offset| value + weight * offset)
    }

    /// The shared HipYawPitch joint with the remaining offset.
    pub fn apply_hip(&self, hip_yaw_pitch: f64) -> f64 {
        hip_yaw_pitch + self.remaining() * self.hip_yaw_pitch
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_offset_decays_smoothly_to_zero() {
        let mut blend = Blend::from_offset(LegJoints::splat(0.5), 0.2);
        // 0.5 rad at 1 rad/s takes 0.5 s, longer than the 0.2 s minimum.
        assert!((blend.apply(LegJoints::splat(1.0)).left.knee_pitch - 1.5).abs() < 1e-12);
        let mut previous = 1.5;
        for _ in 0..50 {
            blend.advance(0.012);
            let value = blend.apply(LegJoints::splat(1.0)).left.knee_pitch;
            assert!(value <= previous && previous - value < 1.5 * BLEND_RATE * 0.012 + 1e-12);
            previous = value;
        }
        assert!((previous - 1.0).abs() < 1e-12);
        assert_eq!(Blend::none().apply(LegJoints::splat(2.0)), LegJoints::splat(2.0));
    }
}
