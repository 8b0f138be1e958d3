//! `station demonstrate`: record demonstration logs in lockstep with the scripted demonstrator.

use clap::Args;

use super::{CommandResult, not_available};

/// Arguments of `station demonstrate`.
#[derive(Debug, Args)]
pub struct DemonstrateArgs {
    /// Use the scripted demonstrator (the only source available headless).
    #[arg(long)]
    pub scripted: bool,
    /// The walk, `playback:FILE`.
    #[arg(long)]
    pub walk: String,
    /// Simulated seconds.
    #[arg(long, default_value_t = 600.0)]
    pub duration: f64,
    /// Seed.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output directory.
    #[arg(long)]
    pub out: std::path::PathBuf,
}

/// Run `station demonstrate`.
pub fn run(_args: DemonstrateArgs) -> CommandResult {
    not_available("demonstrate")
}
