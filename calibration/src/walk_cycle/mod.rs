//! Recorded walk cycles stored as calibration files (kind `walk_cycle`): the mean and variance of the leg
//! commands over the periods of a log, as extracted by `control::walk::extract_walk_cycle`, with a note of
//! where they came from. Validation is the playback check, so a file that loads can be played.

use std::path::{Path, PathBuf};

use control::walk::validate_cycle;
use protocol::{GaitTag, WalkCycle};
use serde::{Deserialize, Serialize};

use crate::file::{FileError, Versioned, load};

pub mod record;

pub use record::{RecordError, record_gait};

/// A walk cycle and its provenance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WalkCycleFile {
    /// The gait the commands came from.
    pub gait: GaitTag,
    /// How the log was made (robot or simulator, terrain, duration, seed).
    pub source: String,
    /// Complete periods averaged.
    pub cycles_used: u32,
    /// Partial periods left out.
    pub cycles_dropped: u32,
    /// The cycle.
    pub cycle: WalkCycle,
}

impl Versioned for WalkCycleFile {
    const KIND: &'static str = "walk_cycle";
    const VERSION: u32 = 1;

    fn validate(&self) -> Result<(), (String, String)> {
        if self.cycles_used == 0 {
            return Err((
                "cycles_used".into(),
                "is 0: a cycle needs at least one period".into(),
            ));
        }
        validate_cycle(&self.cycle).map_err(|error| (format!("cycle.{}", error.field), error.problem))
    }
}

impl WalkCycleFile {
    /// Read and validate a walk-cycle file.
    pub fn load(path: &Path) -> Result<Self, FileError> {
        load(path)
    }
}

/// The directory of shipped walk cycles in the source tree, for tests and tools that regenerate them. A
/// binary must not read it (an installed one has no source tree): it uses [`crate::source::WALK_CYCLE`].
pub fn shipped_directory() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join("walk_cycles")
}

#[cfg(test)]
mod tests;
