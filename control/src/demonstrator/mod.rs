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
//! # Why the sign is negative
//! The station maps a handle tilted forward (positive pitch) to a positive hip-pitch correction, and the
//! agent adds the negated value to the ankle. With the foot on the ground, hip +δ and ankle −δ keep the
//! torso's orientation but lean the whole leg forward by δ, carrying the torso forward over the foot (NAO
//! joint conventions: positive hip pitch swings the leg back, positive ankle pitch points the toes down).
//! The same holds for roll: positive hip roll with negated ankle roll carries the torso to the right. So a
//! torso leaning forward (positive pitch) or to the right (positive roll) is caught by *negative*
//! corrections, and the demonstrator answers a tilt with the opposite handle tilt.
//!
//! # The gain
//! The simulator notes in the reference say torso-tilt feedback on the hips with gain 0.5 prevented falls
//! in a rapier prototype. In this project's simulator, with the 250 ms reaction delay, that gain (5 handle
//! units per radian times γ = 0.1) made the robot walk backwards (−1.6 m in 60 s, seed 1), and gain 1 fell
//! after 16 s; gain 2 (0.2 rad of hip per rad of tilt) walked 6.6 m in 60 s without falling through the
//! demonstration session's pushes. The default is 2; see `docs/demonstration.md` for the runs.

mod model;
mod noise;
#[cfg(test)]
mod tests;

pub use model::{Demonstrator, DemonstratorConfig, DemonstratorError, HandleTilt, HandleTilts};
pub use noise::NormalNoise;
