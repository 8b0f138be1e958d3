//! Building a session's configuration from the command line and the calibration files.

use control::station::{GaitChoices, StationConfig, WalkSource};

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

/// The gait database the station chooses from.
pub fn gait_choices() -> Result<GaitChoices, SetupError> {
    let flat = control::gait::parameters::default_parameters();
    Ok(GaitChoices {
        flat,
        uphill: flat,
        downhill: flat,
    })
}

/// The station core's configuration for a walk choice.
pub fn station_config(walk: &WalkChoice) -> Result<StationConfig, SetupError> {
    let mut config = StationConfig::new(gait_choices()?);
    config.walk = match walk {
        WalkChoice::Gait => WalkSource::Gait,
        WalkChoice::Playback(path) => {
            return Err(format!("{}: walk-cycle playback is not available yet", path.display()).into());
        }
    };
    Ok(config)
}
