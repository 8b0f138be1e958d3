//! The robot's own logic: what runs once per LoLA cycle on the robot, whoever hosts it.
//!
//! [`executor::Executor`] turns sensors and the station's commands into one safe actuation every cycle:
//! the walk program, live corrections, the [`watchdog`] that ends every failsafe in a controlled stand or
//! sit, the poses, fall handling, the [`heading`] held from the gyroscope while walking, [`health`] (hot motors, a flat battery), the status LEDs and the
//! [`limits`] no actuation can bypass. It is pure and clock-free: time, sensors and messages are
//! arguments, nothing here reads a clock, a socket or a file.
//! The same code therefore runs in the `agent` binary on a NAO (behind LoLA and the QUIC link), and in the
//! station's in-process simulator sessions, lockstep and real time. `ci/dependency_guard.py` keeps it free
//! of runtimes, networking, terminals, gamepads, log formats and physics.

pub mod executor;
pub mod heading;
pub mod health;
pub mod limits;
pub mod seat;
pub mod watchdog;
