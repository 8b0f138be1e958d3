//! Building a session's configuration from the command line and the calibration files.

use calibration::gait_database::GaitDatabase;
use calibration::walk_cycle::WalkCycleFile;
use control::station::{GaitChoices, StationConfig, TerrainSetup, WalkSource};

/// Errors while setting a session up, naming the argument or file.
pub type SetupError = Box<dyn std::error::Error + Send + Sync>;

/// What `--walk` asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum WalkChoice {
    /// The analytical gait from the database.
    Gait,
    /// A recorded walk cycle file.
    Playback(std::path::PathBuf),
}

impl WalkChoice {
    /// Parse `gait` or `playback:FILE`.
    pub fn parse(text: &str) -> Result<WalkChoice, SetupError> {
        match text.split_once(':') {
            None if text == "gait" => Ok(WalkChoice::Gait),
            Some(("playback", file)) if !file.is_empty() => Ok(WalkChoice::Playback(file.into())),
            _ => Err(format!("--walk {text:?}: expected `gait` or `playback:FILE`").into()),
        }
    }
}

/// The shipped gait database (`calibration/data/gaits.json`).
pub fn gait_database() -> Result<GaitDatabase, SetupError> {
    Ok(GaitDatabase::load(&calibration::gait_database::shipped_path())?)
}

fn choose(database: &GaitDatabase, names: [&str; 3]) -> Result<GaitChoices, SetupError> {
    let entry = |name: &str| {
        database
            .by_name(name)
            .map(|entry| entry.parameters)
            .ok_or_else(|| {
                format!(
                    "{}: no gait named {name:?}",
                    calibration::gait_database::shipped_path().display()
                )
            })
    };
    Ok(GaitChoices {
        flat: entry(names[0])?,
        uphill: entry(names[1])?,
        downhill: entry(names[2])?,
    })
}

/// The gaits the station chooses from for ordinary walking.
pub fn gait_choices() -> Result<GaitChoices, SetupError> {
    choose(&gait_database()?, ["flat", "uphill", "downhill"])
}

/// The gaits at the TDSM paper's timing (T = 64 samples of 0.1 s, a 12.8 s period in 32 phases), which
/// the terrain data sets and the shipped classifier use.
pub fn paper_gait_choices() -> Result<GaitChoices, SetupError> {
    choose(
        &gait_database()?,
        ["flat-paper", "uphill-paper", "downhill-paper"],
    )
}

/// Where the shipped terrain model lives in the source tree.
pub fn shipped_terrain_model_path() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../calibration/data/tdsm_model.json")
}

/// Terrain recognition with the model at `path`: `Ok(None)` when there is no such file (recognition off,
/// the operator picks gaits), an error naming the file when it exists but cannot be used.
pub fn terrain_setup(path: &std::path::Path) -> Result<Option<TerrainSetup>, SetupError> {
    if !path.exists() {
        return Ok(None);
    }
    let file = calibration::tdsm_model::load(path)?;
    Ok(Some(TerrainSetup {
        model: file.model,
        decider: file.decider.unwrap_or_default(),
    }))
}

/// Which gait database entries a session walks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum GaitTiming {
    /// `flat`, `uphill`, `downhill`: the 0.8 s walk. Its 25 ms phases are shorter than the shipped terrain
    /// model's delay window, so recognition skips them and the operator picks gaits.
    Ordinary,
    /// `flat-paper`, `uphill-paper`, `downhill-paper`: the TDSM paper's 12.8 s period, which the shipped
    /// terrain model was trained at.
    Paper,
}

/// The station core's configuration for a walk choice at a gait timing.
pub fn station_config_at(walk: &WalkChoice, timing: GaitTiming) -> Result<StationConfig, SetupError> {
    let mut config = station_config(walk)?;
    if timing == GaitTiming::Paper {
        config.gaits = paper_gait_choices()?;
    }
    Ok(config)
}

/// The station core's configuration for a walk choice.
pub fn station_config(walk: &WalkChoice) -> Result<StationConfig, SetupError> {
    let mut config = StationConfig::new(gait_choices()?);
    config.terrain = terrain_setup(&shipped_terrain_model_path())?;
    config.walk = match walk {
        WalkChoice::Gait => WalkSource::Gait,
        WalkChoice::Playback(path) => WalkSource::Playback(WalkCycleFile::load(path)?.cycle),
    };
    Ok(config)
}

/// Parse a gait database tag: `flat`, `uphill` or `downhill`.
pub fn gait_tag(text: &str) -> Result<protocol::GaitTag, SetupError> {
    match text.trim() {
        "flat" => Ok(protocol::GaitTag::Flat),
        "uphill" => Ok(protocol::GaitTag::Uphill),
        "downhill" => Ok(protocol::GaitTag::Downhill),
        other => Err(format!("gait {other:?}: expected flat, uphill or downhill").into()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The shipped model must be able to classify the phases of the paper-timed session, and must skip
    /// the ordinary walk's (which is why `--timing paper` exists).
    #[test]
    fn paper_timing_gives_phases_the_shipped_model_can_classify() {
        let window = |config: &StationConfig| {
            let spec = &config.terrain.as_ref().unwrap().model.spec;
            let length = spec.sample_period.as_secs_f64() * (spec.delays as f64 - 1.0);
            (spec.phase_count, length)
        };
        let paper = station_config_at(&WalkChoice::Gait, GaitTiming::Paper).unwrap();
        let (phase_count, window_seconds) = window(&paper);
        for tag in [
            protocol::GaitTag::Flat,
            protocol::GaitTag::Uphill,
            protocol::GaitTag::Downhill,
        ] {
            let gait = paper.gaits.get(tag).unwrap();
            assert_eq!(gait.phase_count, phase_count, "{tag:?}");
            let phase_seconds = gait.period_seconds() / f64::from(gait.phase_count);
            assert!(
                phase_seconds >= window_seconds,
                "{tag:?}: {phase_seconds} s phases"
            );
        }
        // The shipped model carries the decider it was tuned with, and the station uses it.
        let file = calibration::tdsm_model::load(&shipped_terrain_model_path()).unwrap();
        assert_eq!(
            Some(paper.terrain.as_ref().unwrap().decider),
            file.decider,
            "the station must decide with the model's own settings"
        );
        let ordinary = station_config_at(&WalkChoice::Gait, GaitTiming::Ordinary).unwrap();
        let flat = ordinary.gaits.get(protocol::GaitTag::Flat).unwrap();
        assert!(flat.period_seconds() / f64::from(flat.phase_count) < window_seconds);
    }
}
