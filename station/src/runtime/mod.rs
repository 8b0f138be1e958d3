//! Live sessions: the link, the gamepad and the terminal around the pure core.

use crate::cli::Cli;
use crate::commands::{CommandResult, not_available};

/// Open the operator UI for a live (or loopback) session, or review mode with `--replay`.
pub fn operator_session(_cli: &Cli) -> CommandResult {
    not_available("operator UI")
}
