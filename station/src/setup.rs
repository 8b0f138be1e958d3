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

/// Parse a gait database tag: `flat`, `uphill` or `downhill`.
pub fn gait_tag(text: &str) -> Result<protocol::GaitTag, SetupError> {
    match text.trim() {
        "flat" => Ok(protocol::GaitTag::Flat),
        "uphill" => Ok(protocol::GaitTag::Uphill),
        "downhill" => Ok(protocol::GaitTag::Downhill),
        other => Err(format!("gait {other:?}: expected flat, uphill or downhill").into()),
    }
}

/// The same gaits at the TDSM paper's timing (T = 64 samples of 0.1 s, a 12.8 s period, 32 phases),
/// which the terrain data sets and the shipped classifier use.
pub fn paper_timing(gaits: &GaitChoices) -> GaitChoices {
    let paper = control::gait::parameters::paper_parameters();
    let retime = |mut parameters: protocol::GaitParameters| {
        parameters.half_period_samples = paper.half_period_samples;
        parameters.sample_time = paper.sample_time;
        parameters.phase_count = paper.phase_count;
        parameters
    };
    GaitChoices {
        flat: retime(gaits.flat),
        uphill: retime(gaits.uphill),
        downhill: retime(gaits.downhill),
    }
}
