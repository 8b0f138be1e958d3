//! The station's own subcommands, one file each (the lab's tools are in the `lab` crate). Every handler returns an exit code or an error
//! whose message names the file, field or value involved; `main` prints it on one line.

pub mod logs;
pub mod pad;
pub mod pair;
pub mod run;

pub use session::disturbances;

use std::process::ExitCode;

/// What a subcommand returns: an exit code, or an error for `main` to print.
pub type CommandResult = Result<ExitCode, Box<dyn std::error::Error + Send + Sync>>;
