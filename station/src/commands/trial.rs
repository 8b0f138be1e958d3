//! `station trial`: repeated walks until a fall, per method.

use clap::Args;

use super::{CommandResult, not_available};

/// Arguments of `station trial`.
#[derive(Debug, Args)]
pub struct TrialArgs {
    /// `open-loop`, `hand-tuned` or `learned:POLICY`.
    #[arg(long)]
    pub method: String,
    /// Number of runs.
    #[arg(long, default_value_t = 20)]
    pub runs: u32,
    /// Seed of the first run.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Run `station trial`.
pub fn run(_args: TrialArgs) -> CommandResult {
    not_available("trial")
}
