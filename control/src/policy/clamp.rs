//! Bounding corrections and counting every time the bound bites.

use protocol::HipCorrection;

/// Clamps each hip correction to ±`bound` radians and counts the joints it had to clamp, so an operator
/// can see when a policy or a human keeps pushing against the limit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrectionClamp {
    bound: f32,
    clamped: u64,
    rejected: u64,
}

impl CorrectionClamp {
    /// A clamp at ±`bound` rad. A non-finite or negative bound is taken as 0, which passes no correction at
    /// all: a broken configuration must not widen the limit.
    pub fn new(bound: f32) -> Self {
        let bound = if bound.is_finite() && bound > 0.0 {
            bound
        } else {
            0.0
        };
        CorrectionClamp {
            bound,
            clamped: 0,
            rejected: 0,
        }
    }

    /// The bound in rad.
    pub fn bound(&self) -> f32 {
        self.bound
    }

    /// How many joint values have been clamped so far.
    pub fn clamped(&self) -> u64 {
        self.clamped
    }

    /// How many joint values were not finite and were replaced by zero.
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// The correction with every joint within ±bound; non-finite joints become zero and are counted apart.
    pub fn apply(&mut self, correction: HipCorrection) -> HipCorrection {
        HipCorrection {
            left_roll: self.one(correction.left_roll),
            left_pitch: self.one(correction.left_pitch),
            right_roll: self.one(correction.right_roll),
            right_pitch: self.one(correction.right_pitch),
        }
    }

    /// Clamp one value, counting it.
    pub fn one(&mut self, value: f32) -> f32 {
        if !value.is_finite() {
            self.rejected += 1;
            return 0.0;
        }
        if value.abs() > self.bound {
            self.clamped += 1;
            return value.clamp(-self.bound, self.bound);
        }
        value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clamps_and_counts() {
        let mut clamp = CorrectionClamp::new(0.1);
        let out = clamp.apply(HipCorrection {
            left_roll: 0.5,
            left_pitch: -0.05,
            right_roll: -0.3,
            right_pitch: f32::NAN,
        });
        assert_eq!(out.left_roll, 0.1);
        assert_eq!(out.left_pitch, -0.05);
        assert_eq!(out.right_roll, -0.1);
        assert_eq!(out.right_pitch, 0.0);
        assert_eq!((clamp.clamped(), clamp.rejected()), (2, 1));
        let mut broken = CorrectionClamp::new(f32::NAN);
        assert_eq!(broken.one(0.01), 0.0);
        assert_eq!(broken.bound(), 0.0);
    }
}
