//! Safety limits for every actuation the agent writes: non-finite values are rejected (the previous
//! actuation is held), joint targets are clamped to [`protocol::limits::JOINT_LIMITS`], stiffness to 0..1,
//! and each joint may move at most a fixed step per body cycle.
//!
//! [`ActuationLimiter`] is the only way the agent turns a requested actuation into one it writes, so no
//! caller can bypass it. It is pure: the cycle length is configuration, not a clock.

use std::time::Duration;

use protocol::limits::JOINT_LIMITS;
use protocol::{Actuation, JointId, Joints};

/// The default speed limit for joint targets, rad/s. Fast enough to follow the gait (its fastest joint,
/// the knee, moves about 2 rad/s) and to sit down in a second, slow enough that a target jump cannot slam
/// a joint.
pub const DEFAULT_MAX_JOINT_SPEED: f32 = 4.0;

/// Default [`LimiterConfig::max_stiffness_rise`]: from 0 to full stiffness in 0.4 s.
pub const DEFAULT_MAX_STIFFNESS_RISE: f32 = 2.5;

/// How the limiter is tuned.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimiterConfig {
    /// Largest allowed target speed, rad/s.
    pub max_joint_speed: f32,
    /// The body cycle (12 ms for LoLA).
    pub cycle: Duration,
    /// Largest rise of one joint's stiffness, per second. Stiffness falls at once (dropping it is always
    /// safe), but after an outage or on arming it comes back over a few cycles, from the measured value,
    /// so a limp robot is never jerked to its old targets.
    pub max_stiffness_rise: f32,
}

impl Default for LimiterConfig {
    fn default() -> Self {
        LimiterConfig {
            max_joint_speed: DEFAULT_MAX_JOINT_SPEED,
            cycle: Duration::from_millis(12),
            max_stiffness_rise: DEFAULT_MAX_STIFFNESS_RISE,
        }
    }
}

impl LimiterConfig {
    /// The largest rise of one joint's stiffness per cycle.
    pub fn max_stiffness_step(&self) -> f32 {
        self.max_stiffness_rise * self.cycle.as_secs_f32()
    }

    /// The largest change of one joint target per cycle, rad.
    pub fn max_step(&self) -> f32 {
        self.max_joint_speed * self.cycle.as_secs_f32()
    }
}

/// Which part of an actuation a rejected value was in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActuationField {
    /// A target position.
    Position,
    /// A stiffness.
    Stiffness,
}

/// Why a requested actuation was refused as a whole.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("{field:?} of {} is {value}, not finite: the previous actuation is held", joint.name())]
pub struct LimitRejection {
    /// The first offending joint.
    pub joint: JointId,
    /// Position or stiffness.
    pub field: ActuationField,
    /// The value (NaN or ±Inf).
    pub value: f32,
}

/// What [`ActuationLimiter::limit`] did to a request.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LimitOutcome {
    /// The request was applied, possibly clamped and rate-limited.
    Applied {
        /// Values clamped to a joint limit or to 0..1 stiffness in this request.
        clamped: u32,
        /// Joints whose step was cut by the rate limit in this request.
        rate_limited: u32,
    },
    /// The request held a non-finite value; the previous actuation was written again.
    Rejected(LimitRejection),
}

/// Limits every actuation relative to the one before it.
#[derive(Debug, Clone)]
pub struct ActuationLimiter {
    previous: Actuation,
    max_step: f32,
    max_stiffness_step: f32,
    clamp_count: u64,
    rejection_count: u64,
}

impl ActuationLimiter {
    /// Start from `initial` (normally the measured pose with its stiffness), itself made safe: non-finite
    /// targets become the middle of their range, everything is clamped.
    pub fn new(initial: &Actuation, config: LimiterConfig) -> Self {
        let max_step = if config.max_step().is_finite() && config.max_step() > 0.0 {
            config.max_step()
        } else {
            LimiterConfig::default().max_step()
        };
        let max_stiffness_step =
            if config.max_stiffness_step().is_finite() && config.max_stiffness_step() > 0.0 {
                config.max_stiffness_step()
            } else {
                LimiterConfig::default().max_stiffness_step()
            };
        ActuationLimiter {
            previous: sanitise(initial),
            max_step,
            max_stiffness_step,
            clamp_count: 0,
            rejection_count: 0,
        }
    }

    /// The actuation most recently produced.
    pub fn previous(&self) -> &Actuation {
        &self.previous
    }

    /// Values clamped since the limiter was made.
    pub fn clamp_count(&self) -> u64 {
        self.clamp_count
    }

    /// Requests rejected since the limiter was made.
    pub fn rejection_count(&self) -> u64 {
        self.rejection_count
    }

    /// Restart the rate limit from `actuation` (made safe as in [`ActuationLimiter::new`]). Used while the
    /// joints are unstiffened, so that stiffening again starts from where the joints really are.
    pub fn reset_to(&mut self, actuation: &Actuation) {
        self.previous = sanitise(actuation);
    }

    /// Turn `requested` into the actuation to write: rejected if anything is not finite, else clamped and
    /// rate-limited. The returned actuation is always finite and within limits.
    pub fn limit(&mut self, requested: &Actuation) -> (Actuation, LimitOutcome) {
        if let Some(rejection) = first_non_finite(requested) {
            self.rejection_count += 1;
            return (self.previous, LimitOutcome::Rejected(rejection));
        }
        let mut clamped = 0u32;
        let mut rate_limited = 0u32;
        let max_step = self.max_step;
        let position = requested
            .position
            .zip_with(self.previous.position, |joint, target, previous| {
                let range = JOINT_LIMITS.get(joint);
                let inside = range.clamp(target);
                if inside != target {
                    clamped += 1;
                }
                let step = (inside - previous).clamp(-max_step, max_step);
                if step != inside - previous {
                    rate_limited += 1;
                }
                range.clamp(previous + step)
            });
        let max_rise = self.max_stiffness_step;
        let stiffness = requested
            .stiffness
            .zip_with(self.previous.stiffness, |_, value, previous| {
                let inside = value.clamp(0.0, 1.0);
                if inside != value {
                    clamped += 1;
                }
                inside.min(previous + max_rise)
            });
        self.previous = Actuation { position, stiffness };
        self.clamp_count += u64::from(clamped);
        (
            self.previous,
            LimitOutcome::Applied {
                clamped,
                rate_limited,
            },
        )
    }
}

fn first_non_finite(actuation: &Actuation) -> Option<LimitRejection> {
    JointId::ALL.into_iter().find_map(|joint| {
        let position = actuation.position.get(joint);
        let stiffness = actuation.stiffness.get(joint);
        if !position.is_finite() {
            Some(LimitRejection {
                joint,
                field: ActuationField::Position,
                value: position,
            })
        } else if !stiffness.is_finite() {
            Some(LimitRejection {
                joint,
                field: ActuationField::Stiffness,
                value: stiffness,
            })
        } else {
            None
        }
    })
}

fn sanitise(actuation: &Actuation) -> Actuation {
    let position: Joints<f32> = actuation.position.zip_with(JOINT_LIMITS, |_, value, range| {
        if value.is_finite() {
            range.clamp(value)
        } else {
            (range.min + range.max) / 2.0
        }
    });
    let stiffness = actuation.stiffness.map(|value| {
        if value.is_finite() {
            value.clamp(0.0, 1.0)
        } else {
            0.0
        }
    });
    Actuation { position, stiffness }
}

#[cfg(test)]
mod tests;
