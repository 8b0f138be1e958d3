//! The robot-side agent: it owns the 83 Hz LoLA cycle, the active walk program, the joint limits and the
//! watchdog, and serves the station over QUIC.
//!
//! The agent answers every body cycle whatever the network is doing, and a lost link always ends in a
//! controlled stand or sit. It is *not* where decisions about terrain or corrections are made: those come
//! from the station, and the agent only executes them within its limits.

pub mod beacon;
pub mod body;
pub mod cli;
pub mod log;
pub mod server;
pub mod status;
