//! The gait database: one validated parameter set per terrain, stored as the calibration file
//! `calibration/data/gaits.json` (kind `gait_database`).
//!
//! Each entry names the terrain it was tuned for and the slope range it covers. The ordinary entries walk
//! at a 0.5 s half cycle; the `-paper` entries keep the TDSM paper's 12.8 s period and 32 phases for
//! terrain-recognition data collection. Validation runs the gait's own check (ranges, α₁ = 2α₂, every
//! instant reachable within the joint limits), so a file that loads is a file the agent can execute.

use std::path::{Path, PathBuf};

use control::gait::{NAO_LEG, validate};
use protocol::{GaitParameters, GaitTag};
use serde::{Deserialize, Serialize};

use crate::file::{FileError, Versioned, load};

/// One gait of the database.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitEntry {
    /// Unique name, e.g. `uphill` or `uphill-paper`.
    pub name: String,
    /// The tag reported in sensor frames when this gait runs.
    pub tag: GaitTag,
    /// Lowest slope it is meant for, degrees (positive uphill).
    pub slope_minimum_degrees: f64,
    /// Highest slope it is meant for, degrees.
    pub slope_maximum_degrees: f64,
    /// What it is and how it was tuned.
    pub note: String,
    /// The gait itself.
    pub parameters: GaitParameters,
    /// The file name of the terrain model trained at this gait's timing (a shipped model, e.g.
    /// `tdsm_model_ordinary.json`); `None` (and files without the field): no recognition at this timing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain_model: Option<String>,
}

/// All gaits, in lookup order: the first entry with a tag is that tag's default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GaitDatabase {
    /// The entries.
    pub entries: Vec<GaitEntry>,
}

impl Versioned for GaitDatabase {
    const KIND: &'static str = "gait_database";
    const VERSION: u32 = 1;

    fn validate(&self) -> Result<(), (String, String)> {
        for tag in [GaitTag::Flat, GaitTag::Uphill, GaitTag::Downhill] {
            if self.for_tag(tag).is_none() {
                return Err(("entries".into(), format!("has no {tag:?} gait")));
            }
        }
        for (index, entry) in self.entries.iter().enumerate() {
            let field = |name: &str| format!("entries[{index}].{name}");
            if entry.name.is_empty() || self.entries[..index].iter().any(|other| other.name == entry.name) {
                return Err((field("name"), format!("{:?} is empty or used twice", entry.name)));
            }
            if matches!(entry.tag, GaitTag::None) {
                return Err((field("tag"), "is None, which is not a gait".into()));
            }
            let (minimum, maximum) = (entry.slope_minimum_degrees, entry.slope_maximum_degrees);
            if !(minimum.is_finite()
                && maximum.is_finite()
                && minimum <= maximum
                && minimum >= -20.0
                && maximum <= 20.0)
            {
                return Err((
                    field("slope_minimum_degrees"),
                    format!("{minimum}..{maximum} is not an ordered range within ±20°"),
                ));
            }
            validate(&entry.parameters, &NAO_LEG)
                .map_err(|error| (field("parameters"), error.to_string()))?;
        }
        Ok(())
    }
}

impl GaitDatabase {
    /// The first entry with `tag`.
    pub fn for_tag(&self, tag: GaitTag) -> Option<&GaitEntry> {
        self.entries.iter().find(|entry| entry.tag == tag)
    }

    /// The entry called `name`.
    pub fn by_name(&self, name: &str) -> Option<&GaitEntry> {
        self.entries.iter().find(|entry| entry.name == name)
    }

    /// The default entry for a slope of `degrees` (positive uphill): the first whose range covers it,
    /// otherwise the nearest range.
    pub fn for_slope(&self, degrees: f64) -> Option<&GaitEntry> {
        let distance = |entry: &GaitEntry| {
            if degrees < entry.slope_minimum_degrees {
                entry.slope_minimum_degrees - degrees
            } else {
                (degrees - entry.slope_maximum_degrees).max(0.0)
            }
        };
        self.entries
            .iter()
            .filter(|entry| !entry.name.ends_with("-paper"))
            .fold(None, |best: Option<&GaitEntry>, entry| match best {
                Some(best) if distance(best) <= distance(entry) => Some(best),
                _ => Some(entry),
            })
    }

    /// Read and validate a database file.
    pub fn load(path: &Path) -> Result<Self, FileError> {
        load(path)
    }
}

/// Where the shipped database lives in the source tree, for tests and tools that edit it. A binary must
/// not read it (an installed one has no source tree): it uses [`crate::source::GAIT_DATABASE`].
pub fn shipped_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data")
        .join("gaits.json")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::file::parse;

    #[test]
    fn the_shipped_database_loads_and_covers_the_terrains() {
        let database = GaitDatabase::load(&shipped_path()).unwrap();
        assert_eq!(
            database.for_slope(0.0).map(|entry| entry.tag),
            Some(GaitTag::Flat)
        );
        for degrees in [4.0, 5.0] {
            assert_eq!(
                database.for_slope(degrees).map(|entry| entry.tag),
                Some(GaitTag::Uphill)
            );
            assert_eq!(
                database.for_slope(-degrees).map(|entry| entry.tag),
                Some(GaitTag::Downhill)
            );
        }
        let flat = database.for_tag(GaitTag::Flat).map(|entry| entry.parameters);
        assert_eq!(
            flat,
            Some(control::gait::default_parameters()),
            "the flat entry is the default gait"
        );
        let paper = database.by_name("flat-paper").unwrap();
        assert!((paper.parameters.period_seconds() - 12.8).abs() < 1e-9);
        assert_eq!(paper.parameters.phase_count, 32);
    }

    #[test]
    fn broken_databases_are_refused_with_the_field_named() {
        let path = shipped_path();
        let text = std::fs::read_to_string(&path).unwrap();
        let unreachable = text.replacen("\"hip_height\": 0.", "\"hip_height\": 9.", 1);
        let message = parse::<GaitDatabase>(&path, unreachable.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("entries[0].parameters") && message.contains("hip_height"),
            "{message}"
        );
        let typo = text.replacen("\"step_height\"", "\"step_hieght\"", 1);
        let message = parse::<GaitDatabase>(&path, typo.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("step_hieght") && message.contains("gaits.json"),
            "{message}"
        );
        let mut database = GaitDatabase::load(&path).unwrap();
        database.entries.retain(|entry| entry.tag != GaitTag::Downhill);
        assert!(database.validate().unwrap_err().1.contains("Downhill"));
    }
}
