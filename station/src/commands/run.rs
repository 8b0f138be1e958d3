//! `station run`: a headless session, lockstep by default.

use clap::Args;

use super::{CommandResult, not_available};

/// Arguments of `station run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The walk: `gait` or `playback:FILE`.
    #[arg(long, default_value = "gait")]
    pub walk: String,
    /// Terrain course, e.g. `uphill:4` or `flat:1.0,uphill:4:1.5,flat:1.0`.
    #[arg(long, default_value = "flat")]
    pub terrain: String,
    /// Simulated seconds to walk.
    #[arg(long, default_value_t = 60.0)]
    pub duration: f64,
    /// Seed of the simulator noise and disturbances.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Use the real-time loopback link instead of lockstep.
    #[arg(long)]
    pub realtime: bool,
    /// Print one JSON object at the end.
    #[arg(long)]
    pub json: bool,
}

/// Run `station run`.
pub fn run(_args: RunArgs) -> CommandResult {
    not_available("run")
}
