//! A scripted human demonstrator: it watches the torso tilt with a reaction delay and some noise, and
//! tilts two virtual pad handles the way the playback paper's operator tilted the Wiimote and Nunchuk.
//!
//! It exists so that demonstration sessions, policy learning and trials can run in the simulator without a
//! person. Its output is plain handle tilts in −1..1; the station turns those into a pad sample and sends
//! them down exactly the path a real pad's sample takes (deadman, γ scaling, clamp), so nothing downstream
//! knows the difference.
//!
//! # The model
//! - It sees the torso's fused roll and pitch (`Imu::angles`) as they were `reaction_delay` ago (250 ms by
//!   default, a human visual reaction time), so its corrections lag the way a human's do.
//! - Tilts smaller than `dead_zone` are ignored: an operator does not chase every wobble.
//! - It pushes both handles against the pitch, proportionally: handle pitch = −`pitch_gain` · pitch,
//!   saturating at ±1. It leaves roll alone by default (`roll_gain` = 0), because roll feedback does not
//!   prevent this simulator's push falls (see "The gain").
//! - `push_gain` beyond `push_threshold` adds a harder push against a real lean, and `pitch_rate_gain`
//!   answers the pitch rate (gyroscope Y) seen with the same delay. Both are 0 by default: the laws they
//!   stand for did no better than the linear one on the dev seeds
//!   (docs/experiments/nonlinear-and-rate-laws.md).
//! - With `perception_time_constant` above zero it sees the tilt through a first-order low-pass (the lean
//!   rather than each step's wobble). It is off by default, because it did not help.
//! - Its hand adds Gaussian noise (`noise`, in handle units, seeded) and moves with a first-order lag of
//!   `hand_time_constant`, so corrections are smooth like a real wrist.
//!
//! # Why the handles go against the tilt
//! The station maps a handle tilted forward or to the right to a *negative* hip pitch or roll (hip
//! strategy: with NAO joint conventions a positive hip angle turns the torso back, or to the left, relative
//! to the leg, so bending a half forward takes a negative one), and the agent adds the negated value to the
//! ankle. A torso leaning forward (positive pitch) or to the right (positive roll) is therefore answered
//! with the handle tilted back or to the left, which gives a positive hip correction that turns the torso
//! upright. In this project's simulator that sign is the one that helps: hand-tuned torso feedback of
//! +0.1 rad/rad on the hips fell in 3 of 10 pushed 40 s walks against 6 of 10 open-loop, while −0.1 fell
//! in 8 of 10 (seeds 1–10, `station trial --runs 10 --limit 40`). An earlier version of this module used
//! the opposite sign, reasoning from a flat-footed stance (shifting the hips over the feet); the walking
//! robot is mostly on one foot, where the hip term rights the torso directly.
//!
//! # The gain
//! Measured in the frozen simulator on seeds that no benchmark uses
//! (docs/experiments/torso-feedback-gains.md, demonstrator-pitch-gain.md). Undelayed hip-pitch feedback of
//! 0.5–1.0 rad/rad on torso pitch lets 9 of 10 pushed 120 s walks finish. Roll feedback of either sign makes
//! falls more frequent. With the 250 ms delay, 0.75 and 1.0 rad/rad pump the step wobble and fall in every
//! session. The default pitch gain of 5 handle units per rad, times γ = 0.1, gives 0.5 rad/rad. It fell in 4
//! of 10 sessions, against 9 of 10 for open-loop on the same seeds.

mod model;
mod noise;
#[cfg(test)]
mod tests;

pub use model::{
    Demonstrator, DemonstratorConfig, DemonstratorError, HandleTilt, HandleTilts, PERCEPTION_TIME_CONSTANT,
    PITCH_GAIN,
};
pub use noise::NormalNoise;
