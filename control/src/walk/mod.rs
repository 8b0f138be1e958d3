//! Walk programs executed one body cycle at a time: stand, gait, playback and sit, with gait switches at
//! cycle boundaries, plus the extraction of walk cycles from logged commands.
//!
//! [`WalkEngine`] is what the agent's executor steps every 12 ms, [`balance`] is the gyroscope feedback it adds; [`steering`] plans each step of a gait
//! from the walk request, [`blend`] makes its transitions smooth,
//! [`playback`] loops recorded cycles, and [`extraction`] turns a log of gait commands into the mean cycle
//! that playback loops (the playback paper's phase one).

pub mod balance;
pub mod blend;
pub mod engine;
pub mod extraction;
pub mod placement;
pub mod playback;
pub mod steering;
#[cfg(test)]
mod tests;

pub use balance::{BalanceConfig, Balancer};
pub use engine::{WalkEngine, WalkError, WalkOutput};
pub use extraction::{CommandSample, Extraction, ExtractionError, ExtractionSettings, extract_walk_cycle};
pub use placement::{FootPlacer, PlacementConfig};
pub use playback::{CycleError, cycle_duration, sample_cycle, validate_cycle};
