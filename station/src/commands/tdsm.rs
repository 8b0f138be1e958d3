//! `station tdsm`: train and evaluate terrain recognition models.

use clap::{Args, Subcommand};

use super::{CommandResult, not_available};

/// Arguments of `station tdsm`.
#[derive(Debug, Args)]
pub struct TdsmArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: TdsmAction,
}

/// `station tdsm` actions.
#[derive(Debug, Subcommand)]
pub enum TdsmAction {
    /// Train a model from collected logs.
    Train {
        /// Directory of MCAP logs.
        #[arg(long)]
        logs: std::path::PathBuf,
        /// Number of delayed samples per input.
        #[arg(long, default_value_t = 3)]
        delays: usize,
        /// Output model file.
        #[arg(long)]
        out: std::path::PathBuf,
    },
    /// Evaluate a model on collected logs.
    Eval {
        /// Model file.
        #[arg(long)]
        model: std::path::PathBuf,
        /// Directory of MCAP logs.
        #[arg(long)]
        logs: std::path::PathBuf,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
}

/// Run `station tdsm`.
pub fn run(_args: TdsmArgs) -> CommandResult {
    not_available("tdsm")
}
