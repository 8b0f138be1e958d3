//! The pure, deterministic decision core of the NAO control station.
//!
//! Gait generation (cycloid pendulum functions and D-H inverse kinematics), walk-cycle extraction and
//! playback, smoothing filters, time-delay sensory mapping (TDSM), correction policies and gait selection
//! (the robot's own safety logic and actuation limits are in the `robot` crate). It is *not* allowed to
//! touch the world: no I/O, no clock reads, no threads and no unseeded randomness. Time, sensor frames, operator input and seeds are all arguments, which is what lets the same
//! code run live, in lockstep and in replay.
pub mod demonstrator;
pub mod gait;
pub mod imu_calibration;
pub mod pad;
pub mod policy;
pub mod smoothing;
pub mod station;
pub mod tdsm;
pub mod terrain;
pub mod walk;
