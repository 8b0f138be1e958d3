//! Building a session's configuration from the command line and the calibration files.
//!
//! Every calibration comes through `calibration::source`: a file named by a flag, else the user's
//! override in `~/.config/nao-station/calibration/`, else the copy built into the binary
//! (docs/calibration.md). The free functions here (`station_config`, `gait_choices`, ...) use the
//! process's calibration, which is what `runtime`, the benches and the tests build sessions with; commands
//! that take calibration flags use the methods of their own [`Calibration`].

mod sources;

use calibration::gait_database::GaitDatabase;
use control::station::{GaitChoices, StationConfig, WalkSource};

pub use sources::{
    Calibration, CalibrationArgs, announce, process_calibration, resolve_gait_database,
    resolve_hand_tuned_policy, resolve_learned_policy, resolve_terrain_model, resolve_walk_cycle,
    use_for_process, user_calibration_directory,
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
    /// `flat`, `uphill`, `downhill`: the 0.8 s walk. Its 25 ms phases are shorter than the shipped terrain
    /// model's delay window, so recognition skips them and the operator picks gaits.
    Ordinary,
    /// `flat-paper`, `uphill-paper`, `downhill-paper`: the TDSM paper's 12.8 s period, which the shipped
    /// terrain model was trained at.
    Paper,
}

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

    /// The station core's configuration for a walk choice at a gait timing, with terrain recognition on.
    pub fn station_config_at(
        &self,
        walk: &WalkChoice,
        timing: GaitTiming,
    ) -> Result<StationConfig, SetupError> {
        let mut config = StationConfig::new(self.gait_choices_at(timing)?);
        config.terrain = Some(self.terrain());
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

    /// The shipped model must be able to classify the phases of the paper-timed session, and must skip
    /// the ordinary walk's (which is why `--timing paper` exists).
    #[test]
    fn paper_timing_gives_phases_the_shipped_model_can_classify() {
        let window = |config: &StationConfig| {
            let spec = &config.terrain.as_ref().unwrap().model.spec;
            let length = spec.sample_period.as_secs_f64() * (spec.delays as f64 - 1.0);
            (spec.phase_count, length)
        };
        let embedded = Calibration {
            gaits: calibration::source::resolve(&calibration::source::GAIT_DATABASE, None, None).unwrap(),
            terrain_model: calibration::source::resolve(&calibration::source::TDSM_MODEL, None, None)
                .unwrap(),
        };
        let paper = embedded
            .station_config_at(&WalkChoice::Gait, GaitTiming::Paper)
            .unwrap();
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
        assert_eq!(
            Some(paper.terrain.as_ref().unwrap().decider),
            embedded.terrain_model.value.decider,
            "the station must decide with the model's own settings"
        );
        let ordinary = embedded
            .station_config_at(&WalkChoice::Gait, GaitTiming::Ordinary)
            .unwrap();
        let flat = ordinary.gaits.get(protocol::GaitTag::Flat).unwrap();
        assert!(flat.period_seconds() / f64::from(flat.phase_count) < window_seconds);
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
