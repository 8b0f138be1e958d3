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
//! - It pushes both handles against the tilt, proportionally: handle = −gain · tilt, saturating at ±1.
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
//! The reference's rapier prototype found gain 0.5 on the hips to stop falls. Here the default is 2 handle
//! units per radian, times γ = 0.1: 0.2 rad of hip per rad of tilt, which with the 250 ms delay walked a
//! 60 s demonstration session with pushes without falling (5.6 m, seed 1).

mod model;
mod noise;
#[cfg(test)]
mod tests;

pub use model::{
    Demonstrator, DemonstratorConfig, DemonstratorError, HandleTilt, HandleTilts, PERCEPTION_TIME_CONSTANT,
    PITCH_GAIN,
};
pub use noise::NormalNoise;
