//! `station collect`: record terrain data sets in the lockstep simulator.

use clap::Args;

use super::{CommandResult, not_available};

/// Arguments of `station collect`.
#[derive(Debug, Args)]
pub struct CollectArgs {
    /// Terrains, e.g. `flat,uphill:4,downhill:4`.
    #[arg(long, default_value = "flat,uphill:4,downhill:4")]
    pub terrains: String,
    /// Data sets per terrain.
    #[arg(long, default_value_t = 10)]
    pub sets: u32,
    /// Walk periods per data set.
    #[arg(long, default_value_t = 10)]
    pub periods: u32,
    /// Seed of the first set.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output directory for the MCAP logs.
    #[arg(long)]
    pub out: std::path::PathBuf,
}

/// Run `station collect`.
pub fn run(_args: CollectArgs) -> CommandResult {
    not_available("collect")
}
