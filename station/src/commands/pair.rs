//! `station pair`: show this station's key fingerprint and accept an agent's.

use clap::Args;

use super::{CommandResult, not_available};

/// Arguments of `station pair`.
#[derive(Debug, Args)]
pub struct PairArgs {
    /// Fingerprint of an agent to trust.
    #[arg(long)]
    pub accept: Option<String>,
}

/// Run `station pair`.
pub fn run(_args: PairArgs) -> CommandResult {
    not_available("pair")
}
