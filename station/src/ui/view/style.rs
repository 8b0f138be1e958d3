//! Colours and words for the states that matter. Every state is shown with a word as well as a colour, so
//! the screen reads the same on a monochrome terminal or to a colour-blind operator.

use std::time::Duration;

use protocol::ArmState;
use ratatui::style::{Color, Modifier, Style};

use crate::ui::events::Severity;
use crate::ui::review::TimelineKind;
use crate::ui::snapshot::LinkState;
use crate::ui::telemetry::TerrainClass;

/// The emergency-stop colour, also asserted by the snapshot tests.
pub const EMERGENCY_STYLE: Style = Style::new()
    .fg(Color::White)
    .bg(Color::Red)
    .add_modifier(Modifier::BOLD);

/// Word and style for the arm state. `latched` is the UI's own latch, shown before the agent confirms.
pub fn arm_badge(arm: ArmState, latched: bool) -> (&'static str, Style) {
    if latched || arm == ArmState::EmergencyStopped {
        return (" EMERGENCY STOP ", EMERGENCY_STYLE);
    }
    match arm {
        ArmState::Armed => (
            " ARMED ",
            Style::new()
                .fg(Color::Black)
                .bg(Color::Yellow)
                .add_modifier(Modifier::BOLD),
        ),
        _ => (" DISARMED ", Style::new().fg(Color::Black).bg(Color::Green)),
    }
}

/// Word and style for the link state.
pub fn link_badge(state: LinkState) -> (&'static str, Style) {
    match state {
        LinkState::Connected => (" LINK OK ", Style::new().fg(Color::Black).bg(Color::Green)),
        LinkState::InProcess => (" LOCAL SIM ", Style::new().fg(Color::Black).bg(Color::Green)),
        LinkState::Connecting => (" CONNECTING ", Style::new().fg(Color::Black).bg(Color::Yellow)),
        LinkState::Lost => (" LINK LOST ", EMERGENCY_STYLE),
        LinkState::ReadOnly => (" READ-ONLY ", Style::new().fg(Color::Black).bg(Color::Cyan)),
        LinkState::TelemetryOnly => (
            " TELEMETRY ONLY ",
            Style::new().fg(Color::Black).bg(Color::Magenta),
        ),
    }
}

/// The colour of a terrain class in the strip and the estimate.
pub fn terrain_colour(class: TerrainClass) -> Color {
    match class {
        TerrainClass::Flat => Color::Green,
        TerrainClass::Uphill => Color::LightRed,
        TerrainClass::Downhill => Color::LightBlue,
    }
}

/// The style of an event line.
pub fn severity_style(severity: Severity) -> Style {
    match severity {
        Severity::Info => Style::new(),
        Severity::Warning => Style::new().fg(Color::Yellow),
        Severity::Critical => Style::new().fg(Color::Red).add_modifier(Modifier::BOLD),
    }
}

/// The colour of a timeline mark.
pub fn timeline_colour(kind: TimelineKind) -> Color {
    match kind {
        TimelineKind::Fall => Color::Red,
        TimelineKind::EmergencyStop => Color::LightRed,
        TimelineKind::GaitSwitch => Color::Cyan,
        TimelineKind::TerrainChange => Color::Green,
        TimelineKind::Demonstration => Color::Yellow,
        TimelineKind::Push => Color::LightMagenta,
        TimelineKind::TrueTerrain => Color::LightBlue,
    }
}

/// The style of a key in the hint bar.
pub const KEY_STYLE: Style = Style::new().fg(Color::Black).bg(Color::Gray);

/// Labels and dim text.
pub const DIM_STYLE: Style = Style::new().fg(Color::DarkGray);

/// A short duration: `850 ms`, `4.2 s`, `3m07s`.
pub fn short_duration(duration: Duration) -> String {
    let seconds = duration.as_secs_f64();
    if seconds < 1.0 {
        format!("{} ms", duration.as_millis())
    } else if seconds < 60.0 {
        format!("{seconds:.1} s")
    } else {
        let whole = duration.as_secs();
        format!("{}m{:02}s", whole / 60, whole % 60)
    }
}

/// A session time: `mm:ss.s`.
pub fn clock(duration: Duration) -> String {
    let tenths = duration.as_millis() / 100;
    format!("{:02}:{:02}.{}", tenths / 600, (tenths / 10) % 60, tenths % 10)
}

/// A file size: `512 B`, `12.3 kB`, `4.5 MB`, `1.2 GB`.
pub fn bytes(count: u64) -> String {
    const UNITS: [&str; 4] = ["B", "kB", "MB", "GB"];
    let mut value = count as f64;
    let mut unit = 0;
    while value >= 1000.0 && unit + 1 < UNITS.len() {
        value /= 1000.0;
        unit += 1;
    }
    if unit == 0 {
        format!("{count} B")
    } else {
        format!("{value:.1} {}", UNITS[unit])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_durations_sizes_and_clocks() {
        assert_eq!(short_duration(Duration::from_millis(850)), "850 ms");
        assert_eq!(short_duration(Duration::from_millis(4240)), "4.2 s");
        assert_eq!(short_duration(Duration::from_secs(187)), "3m07s");
        assert_eq!(bytes(512), "512 B");
        assert_eq!(bytes(12_345_678), "12.3 MB");
        assert_eq!(clock(Duration::from_millis(83_450)), "01:23.4");
    }

    #[test]
    fn every_arm_state_has_a_distinct_word() {
        let words: Vec<&str> = [ArmState::Disarmed, ArmState::Armed, ArmState::EmergencyStopped]
            .iter()
            .map(|arm| arm_badge(*arm, false).0)
            .collect();
        assert_eq!(words, vec![" DISARMED ", " ARMED ", " EMERGENCY STOP "]);
        assert_eq!(arm_badge(ArmState::Armed, true).0, " EMERGENCY STOP ");
    }
}
