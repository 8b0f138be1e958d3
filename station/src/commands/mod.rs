//! The subcommands of the station binary, one file each. Every handler returns an exit code or an error
//! whose message names the file, field or value involved; `main` prints it on one line.

pub mod collect;
pub mod demonstrate;
pub mod logs;
pub mod pad;
pub mod pair;
pub mod policy;
pub mod run;
pub mod tdsm;
pub mod trial;

pub use session::disturbances;

use std::process::ExitCode;

/// What a subcommand returns: an exit code, or an error for `main` to print.
pub type CommandResult = Result<ExitCode, Box<dyn std::error::Error + Send + Sync>>;
