//! `station policy`: learn correction policies from demonstrations, and show them.

use clap::{Args, Subcommand};

use super::{CommandResult, not_available};

/// Arguments of `station policy`.
#[derive(Debug, Args)]
pub struct PolicyArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: PolicyAction,
}

/// `station policy` actions.
#[derive(Debug, Subcommand)]
pub enum PolicyAction {
    /// Learn a per-bin policy from demonstration logs.
    Learn {
        /// Directory of demonstration logs.
        #[arg(long)]
        logs: std::path::PathBuf,
        /// Output policy file.
        #[arg(long)]
        out: std::path::PathBuf,
    },
    /// Print a policy and plot it.
    Show {
        /// Policy file.
        policy: std::path::PathBuf,
    },
}

/// Run `station policy`.
pub fn run(_args: PolicyArgs) -> CommandResult {
    not_available("policy")
}
