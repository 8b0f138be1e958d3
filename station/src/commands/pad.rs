//! `station pad`: gamepad tools.

use clap::{Args, Subcommand};

use super::{CommandResult, not_available};

/// Arguments of `station pad`.
#[derive(Debug, Args)]
pub struct PadArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: PadAction,
}

/// `station pad` actions.
#[derive(Debug, Subcommand)]
pub enum PadAction {
    /// Calibrate a connected gamepad axis by axis.
    Calibrate,
}

/// Run `station pad`.
pub fn run(_args: PadArgs) -> CommandResult {
    not_available("pad")
}
