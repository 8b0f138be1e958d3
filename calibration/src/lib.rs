//! Typed, versioned and validated calibration files, and the procedures that make them.
//!
//! Gamepad calibration, the gait database per terrain, TDSM models, walk cycles and learned policies are
//! stored here as files that are written atomically and refused with an error naming the file, the field and
//! the value when they are wrong. This crate is *not* where those artefacts are computed: the algorithms are
//! in `control`, and this crate only gives them a durable, checked form.
//!
//! The shipped files in `calibration/data` are compiled in; [`source`] picks, for each, a file named on the
//! command line, the user's override or that embedded default, and says which.

pub mod file;
pub mod gait_database;
pub mod imu;
pub mod pad;
pub mod policy;
pub mod source;
pub mod tdsm_model;
pub mod walk_cycle;
