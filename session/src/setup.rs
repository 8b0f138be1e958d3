//! Building a session's configuration from the command line and the calibration files.
//!
//! Every calibration comes through `calibration::source`: a file named by a flag, else the user's
//! override in `~/.config/nao-station/calibration/`, else the copy built into the binary
//! (docs/calibration.md). The free functions here (`station_config`, `gait_choices`, ...) use the
//! process's calibration, which is what `runtime`, the benches and the tests build sessions with; commands
//! that take calibration flags use the methods of their own [`Calibration`].

mod sources;

use calibration::gait_database::GaitDatabase;
use control::station::{GaitChoices, StationConfig, TerrainSetup, WalkSource};

pub use sources::{
    Calibration, CalibrationArgs, announce, load_imu_calibration, process_calibration, resolve_gait_database,
    resolve_hand_tuned_policy, resolve_learned_policy, resolve_terrain_model, resolve_terrain_model_named,
    resolve_walk_cycle, use_for_process, user_calibration_directory,
};

/// Errors while setting a session up, naming the argument or file.
pub type SetupError = Box<dyn std::error::Error + Send + Sync>;

/// What `--walk` asked for.
#[derive(Debug, Clone, PartialEq)]
pub enum WalkChoice {
    /// The analytical gait from the database.
    Gait,
    /// A recorded walk cycle file.
    Playback(std::path::PathBuf),
    /// The shipped walk cycle, or the user's `walk_cycle.json` override.
    ShippedPlayback,
}

impl WalkChoice {
    /// Parse `gait`, `playback` (the shipped walk cycle) or `playback:FILE`.
    pub fn parse(text: &str) -> Result<WalkChoice, SetupError> {
        match text.split_once(':') {
            None if text == "gait" => Ok(WalkChoice::Gait),
            None if text == "playback" => Ok(WalkChoice::ShippedPlayback),
            Some(("playback", file)) if !file.is_empty() => Ok(WalkChoice::Playback(file.into())),
            _ => Err(format!("--walk {text:?}: expected `gait`, `playback` or `playback:FILE`").into()),
        }
    }
}

/// Which gait database entries a session walks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum GaitTiming {
    /// `flat`, `uphill`, `downhill`: the 0.8 s walk, recognised by the terrain model its entries name
    /// (`tdsm_model_ordinary.json`).
    Ordinary,
    /// `flat-paper`, `uphill-paper`, `downhill-paper`: the TDSM paper's 12.8 s period, recognised by
    /// `tdsm_model.json`.
    Paper,
}

impl std::fmt::Display for GaitTiming {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter.write_str(match self {
            GaitTiming::Ordinary => "ordinary",
            GaitTiming::Paper => "paper",
        })
    }
}

/// How far a terrain model's gait period may differ from the gaits' before loading refuses it (the delay
/// line's own check of the stream uses the same tolerance).
const PERIOD_TOLERANCE: f64 = control::tdsm::PERIOD_TOLERANCE;

impl GaitTiming {
    /// The database entries for flat, uphill and downhill at this timing.
    fn entry_names(self) -> [&'static str; 3] {
        match self {
            GaitTiming::Ordinary => ["flat", "uphill", "downhill"],
            GaitTiming::Paper => ["flat-paper", "uphill-paper", "downhill-paper"],
        }
    }
}

impl Calibration {
    /// The gaits the station chooses from at `timing`; a database without one of them is an error naming
    /// the database and the entry.
    pub fn gait_choices_at(&self, timing: GaitTiming) -> Result<GaitChoices, SetupError> {
        let database = &self.gaits.value;
        let [flat, uphill, downhill] = timing.entry_names();
        let entry = |name: &str| {
            database
                .by_name(name)
                .map(|entry| entry.parameters)
                .ok_or_else(|| format!("{}: no gait named {name:?}", self.gaits.description()))
        };
        Ok(GaitChoices {
            flat: entry(flat)?,
            uphill: entry(uphill)?,
            downhill: entry(downhill)?,
        })
    }

    /// Terrain recognition for the gaits of `timing`: the model the flat entry names (or the flag's), with
    /// its decider. `Ok(Err(reason))` when this timing has no model, for the operator to read. A model
    /// trained at another gait period is an error naming both periods.
    pub fn terrain_at(&self, timing: GaitTiming) -> Result<Result<TerrainSetup, String>, SetupError> {
        let database = &self.gaits.value;
        let [flat, _, _] = timing.entry_names();
        let entry = database
            .by_name(flat)
            .ok_or_else(|| format!("{}: no gait named {flat:?}", self.gaits.description()))?;
        let resolved = match (&self.terrain_model_flag, &entry.terrain_model) {
            (Some(path), _) => crate::setup::resolve_terrain_model(Some(path.as_path()))?,
            (None, Some(name)) => self.terrain_model_named(name)?,
            (None, None) => {
                return Ok(Err(format!(
                    "no terrain model for the {timing} gaits' timing ({}: entry {flat:?} names none)",
                    self.gaits.description()
                )));
            }
        };
        let gait_period = entry.parameters.period_seconds();
        if let Some(model_period) = resolved.value.model.spec.gait_period {
            let model_period = model_period.as_secs_f64();
            if (model_period - gait_period).abs() > PERIOD_TOLERANCE * model_period {
                return Err(format!(
                    "{} was trained at a {model_period:.3} s gait period, but the {timing} gaits ({flat:?} in \
                     {}) walk a {gait_period:.3} s period; train a model at this timing or pick the other \
                     --timing",
                    resolved.description(),
                    self.gaits.description()
                )
                .into());
            }
        }
        Ok(Ok(Calibration::terrain_setup(&resolved.value)))
    }

    /// The station core's configuration for a walk choice at a gait timing, with terrain recognition on
    /// when the timing has a model (else `terrain_unavailable` says why).
    pub fn station_config_at(
        &self,
        walk: &WalkChoice,
        timing: GaitTiming,
    ) -> Result<StationConfig, SetupError> {
        let mut config = StationConfig::new(self.gait_choices_at(timing)?);
        match self.terrain_at(timing)? {
            Ok(setup) => config.terrain = Some(setup),
            Err(reason) => config.terrain_unavailable = Some(reason),
        }
        config.walk = match walk {
            WalkChoice::Gait => WalkSource::Gait,
            WalkChoice::Playback(path) => WalkSource::Playback(resolve_walk_cycle(Some(path))?.value.cycle),
            WalkChoice::ShippedPlayback => WalkSource::Playback(resolve_walk_cycle(None)?.value.cycle),
        };
        Ok(config)
    }
}

/// The process's gait database (embedded unless overridden, see docs/calibration.md).
pub fn gait_database() -> Result<GaitDatabase, SetupError> {
    Ok(process_calibration()?.gaits.value.clone())
}

/// The gaits the station chooses from for ordinary walking.
pub fn gait_choices() -> Result<GaitChoices, SetupError> {
    process_calibration()?.gait_choices_at(GaitTiming::Ordinary)
}

/// The gaits at the TDSM paper's timing (T = 64 samples of 0.1 s, a 12.8 s period in 32 phases), which
/// the terrain data sets and the shipped classifier use.
pub fn paper_gait_choices() -> Result<GaitChoices, SetupError> {
    process_calibration()?.gait_choices_at(GaitTiming::Paper)
}

/// The station core's configuration for a walk choice at a gait timing, from the process's calibration.
pub fn station_config_at(walk: &WalkChoice, timing: GaitTiming) -> Result<StationConfig, SetupError> {
    process_calibration()?.station_config_at(walk, timing)
}

/// The station core's configuration for a walk choice at the ordinary timing.
pub fn station_config(walk: &WalkChoice) -> Result<StationConfig, SetupError> {
    station_config_at(walk, GaitTiming::Ordinary)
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

    fn embedded() -> Calibration {
        Calibration {
            gaits: calibration::source::resolve(&calibration::source::GAIT_DATABASE, None, None).unwrap(),
            terrain_model_flag: None,
        }
    }

    /// Each timing's gaits name a shipped model trained at their period, and the station decides with
    /// the settings stored in that model.
    #[test]
    fn every_timing_recognises_terrain_with_a_model_of_its_own_period() {
        let calibration = embedded();
        for timing in [GaitTiming::Ordinary, GaitTiming::Paper] {
            let config = calibration.station_config_at(&WalkChoice::Gait, timing).unwrap();
            let terrain = config
                .terrain
                .as_ref()
                .unwrap_or_else(|| panic!("{timing}: no model"));
            let model_period = terrain.model.spec.gait_period.unwrap().as_secs_f64();
            for tag in [
                protocol::GaitTag::Flat,
                protocol::GaitTag::Uphill,
                protocol::GaitTag::Downhill,
            ] {
                let gait = config.gaits.get(tag).unwrap();
                assert!(
                    (gait.period_seconds() - model_period).abs() < 1e-9,
                    "{timing} {tag:?}: gait {} s, model {model_period} s",
                    gait.period_seconds()
                );
            }
            let [flat, _, _] = timing.entry_names();
            let name = calibration
                .gaits
                .value
                .by_name(flat)
                .unwrap()
                .terrain_model
                .clone()
                .unwrap();
            let file = calibration.terrain_model_named(&name).unwrap().value;
            assert_eq!(terrain.decider, file.decider.unwrap_or_default(), "{timing}");
        }
    }

    /// A model trained at the paper's period, forced onto the ordinary walk, is refused with both periods.
    #[test]
    fn a_model_of_another_period_is_refused_naming_both() {
        let directory = std::env::temp_dir().join(format!("setup-period-{}", std::process::id()));
        std::fs::create_dir_all(&directory).unwrap();
        let path = directory.join("paper.json");
        std::fs::write(&path, calibration::source::TDSM_MODEL.bytes).unwrap();
        let calibration = Calibration {
            terrain_model_flag: Some(path),
            ..embedded()
        };
        let message = calibration
            .station_config_at(&WalkChoice::Gait, GaitTiming::Ordinary)
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("12.800 s") && message.contains("0.800 s"),
            "{message}"
        );
        std::fs::remove_dir_all(directory).unwrap();
    }

    /// A database whose entries name no model gives a session without recognition and says why.
    #[test]
    fn a_timing_without_a_model_says_why() {
        let mut calibration = embedded();
        for entry in &mut calibration.gaits.value.entries {
            entry.terrain_model = None;
        }
        let config = calibration
            .station_config_at(&WalkChoice::Gait, GaitTiming::Ordinary)
            .unwrap();
        assert!(config.terrain.is_none());
        let reason = config.terrain_unavailable.unwrap();
        assert!(
            reason.contains("no terrain model for the ordinary gaits"),
            "{reason}"
        );
    }

    #[test]
    fn walk_choices_parse_and_bad_ones_are_named() {
        assert_eq!(WalkChoice::parse("gait").unwrap(), WalkChoice::Gait);
        assert_eq!(
            WalkChoice::parse("playback").unwrap(),
            WalkChoice::ShippedPlayback
        );
        assert_eq!(
            WalkChoice::parse("playback:/tmp/w.json").unwrap(),
            WalkChoice::Playback("/tmp/w.json".into())
        );
        let message = WalkChoice::parse("playback:").unwrap_err().to_string();
        assert!(message.contains("\"playback:\""), "{message}");
    }

    /// Recognition is on by default: the process calibration always has a model (the embedded one when
    /// nobody overrides it).
    #[test]
    fn recognition_is_on_without_any_file() {
        let config = station_config(&WalkChoice::Gait).unwrap();
        assert!(config.terrain.is_some());
    }
}
