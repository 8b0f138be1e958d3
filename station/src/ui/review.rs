//! Review-mode data (`station --replay FILE`): where the replay is in the log, how fast it runs, and the
//! timeline of notable events (falls, gait switches, terrain changes, emergency stops, demonstrations).

use std::path::PathBuf;
use std::time::Duration;

/// What a timeline mark stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TimelineKind {
    /// The robot fell.
    Fall,
    /// The gait changed.
    GaitSwitch,
    /// The terrain estimate changed.
    TerrainChange,
    /// The operator pressed the emergency stop.
    EmergencyStop,
    /// A corrective demonstration (deadman held) started.
    Demonstration,
}

impl TimelineKind {
    /// One letter for the timeline strip.
    pub fn letter(self) -> char {
        match self {
            TimelineKind::Fall => 'F',
            TimelineKind::GaitSwitch => 'G',
            TimelineKind::TerrainChange => 'T',
            TimelineKind::EmergencyStop => 'E',
            TimelineKind::Demonstration => 'D',
        }
    }

    /// A word for the legend.
    pub fn label(self) -> &'static str {
        match self {
            TimelineKind::Fall => "fall",
            TimelineKind::GaitSwitch => "gait",
            TimelineKind::TerrainChange => "terrain",
            TimelineKind::EmergencyStop => "e-stop",
            TimelineKind::Demonstration => "demo",
        }
    }

    /// Precedence when several events share one timeline cell: the most serious is shown.
    pub fn precedence(self) -> u8 {
        match self {
            TimelineKind::Fall => 4,
            TimelineKind::EmergencyStop => 3,
            TimelineKind::Demonstration => 2,
            TimelineKind::GaitSwitch => 1,
            TimelineKind::TerrainChange => 0,
        }
    }
}

/// One mark on the timeline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TimelineEvent {
    /// Time from the start of the log.
    pub at: Duration,
    /// What happened.
    pub kind: TimelineKind,
}

/// The replay's position and transport state.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ReviewStatus {
    /// The log being reviewed.
    pub file: PathBuf,
    /// Current position from the start of the log.
    pub position: Duration,
    /// Length of the log.
    pub duration: Duration,
    /// Playback speed, 1.0 = real time.
    pub speed: f64,
    /// Whether playback is paused.
    pub paused: bool,
    /// Notable events, in time order.
    pub events: Vec<TimelineEvent>,
}

impl ReviewStatus {
    /// How far through the log the position is, 0..1 (0 for an empty log).
    pub fn progress(&self) -> f64 {
        if self.duration.is_zero() {
            return 0.0;
        }
        (self.position.as_secs_f64() / self.duration.as_secs_f64()).clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn progress_is_clamped_and_safe_for_empty_logs() {
        let mut review = ReviewStatus {
            position: Duration::from_secs(5),
            duration: Duration::from_secs(20),
            ..ReviewStatus::default()
        };
        assert_eq!(review.progress(), 0.25);
        review.position = Duration::from_secs(30);
        assert_eq!(review.progress(), 1.0);
        review.duration = Duration::ZERO;
        assert_eq!(review.progress(), 0.0);
    }
}
