//! Review-mode data (`station --replay FILE`): where the replay is in the log, how fast it runs, and the
//! timeline of notable events (falls, gait switches, terrain decisions, true terrain changes, pushes,
//! emergency stops, demonstrations); and how review must look unlike a live session: a REVIEW header in its
//! own colour that names the recorded states as recorded, never as live badges, and timeline marks that
//! never hide each other.

use std::path::PathBuf;
use std::time::Duration;

use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};

use crate::ui::snapshot::{LinkState, UiSnapshot};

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
    /// The simulator pushed the robot.
    Push,
    /// The true terrain under the robot changed (the simulator's course, not the estimate).
    TrueTerrain,
}

/// Every kind, in the legend's order.
pub const TIMELINE_KINDS: [TimelineKind; 7] = [
    TimelineKind::Fall,
    TimelineKind::EmergencyStop,
    TimelineKind::Push,
    TimelineKind::Demonstration,
    TimelineKind::GaitSwitch,
    TimelineKind::TerrainChange,
    TimelineKind::TrueTerrain,
];

impl TimelineKind {
    /// One letter for the timeline strip.
    pub fn letter(self) -> char {
        match self {
            TimelineKind::Fall => 'F',
            TimelineKind::GaitSwitch => 'G',
            TimelineKind::TerrainChange => 'T',
            TimelineKind::EmergencyStop => 'E',
            TimelineKind::Demonstration => 'D',
            TimelineKind::Push => 'P',
            TimelineKind::TrueTerrain => 'S',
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
            TimelineKind::Push => "push",
            TimelineKind::TrueTerrain => "true slope",
        }
    }

    /// Precedence when several events share one timeline cell: the most serious is shown.
    pub fn precedence(self) -> u8 {
        match self {
            TimelineKind::Fall => 4,
            TimelineKind::EmergencyStop => 3,
            TimelineKind::Push => 3,
            TimelineKind::Demonstration => 2,
            TimelineKind::GaitSwitch => 1,
            TimelineKind::TerrainChange => 0,
            TimelineKind::TrueTerrain => 0,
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
    /// Whether the timeline has been read from the whole log yet (it is built after opening).
    pub timeline_ready: bool,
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

/// One cell of the timeline strip: the kind shown there, and how many marks of that kind it stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlacedMark {
    /// What happened.
    pub kind: TimelineKind,
    /// Marks of this kind that fell into the cell (shown as a count when more than one).
    pub count: u32,
}

/// The column of `at` along a strip `width` cells wide.
pub fn timeline_column(duration: Duration, at: Duration, width: usize) -> usize {
    if duration.is_zero() || width == 0 {
        return 0;
    }
    let fraction = (at.as_secs_f64() / duration.as_secs_f64()).clamp(0.0, 1.0);
    ((fraction * (width - 1) as f64).round() as usize).min(width - 1)
}

/// Place the timeline's marks on a strip `width` cells wide so that none hides another: marks of one kind
/// in one cell become one mark with a count, and a mark of another kind whose cell is taken moves to the
/// nearest free cell (the most serious kinds are placed first, so they keep their exact place). Only when
/// the strip has fewer cells than distinct marks does a mark fail to find one; the cell nearest its place
/// then shows `+` ([`overflowed`]).
pub fn place_marks(events: &[TimelineEvent], duration: Duration, width: usize) -> Vec<Option<PlacedMark>> {
    let mut cells: Vec<Option<PlacedMark>> = vec![None; width];
    if width == 0 {
        return cells;
    }
    // Distinct (cell, kind) marks with their counts.
    let mut wanted: Vec<(usize, TimelineKind, u32)> = Vec::new();
    for event in events {
        let column = timeline_column(duration, event.at, width);
        match wanted
            .iter_mut()
            .find(|(at, kind, _)| *at == column && *kind == event.kind)
        {
            Some(found) => found.2 += 1,
            None => wanted.push((column, event.kind, 1)),
        }
    }
    wanted.sort_by_key(|(column, kind, _)| (std::cmp::Reverse(kind.precedence()), *column));
    for (column, kind, count) in wanted {
        let free = (0..width).find_map(|distance| {
            [column.checked_sub(distance), Some(column + distance)]
                .into_iter()
                .flatten()
                .find(|candidate| *candidate < width && cells[*candidate].is_none())
        });
        match free {
            Some(cell) => cells[cell] = Some(PlacedMark { kind, count }),
            None => {
                if let Some(PlacedMark { count: shown, .. }) = &mut cells[column] {
                    *shown = OVERFLOW;
                }
            }
        }
    }
    cells
}

/// The count a cell carries when marks did not all fit ([`place_marks`]).
const OVERFLOW: u32 = u32::MAX;

/// Whether a placed mark stands for marks that did not fit.
pub fn overflowed(mark: &PlacedMark) -> bool {
    mark.count == OVERFLOW
}

/// The text of one placed mark: its letter, or for several of a kind the count (up to 9, then `+`).
pub fn mark_text(mark: &PlacedMark) -> char {
    match mark.count {
        0 | 1 => mark.kind.letter(),
        count @ 2..=9 => char::from_digit(count, 10).unwrap_or('+'),
        _ => '+',
    }
}

/// The digit keys jump through the log in tenths: `0` the start, `5` the middle, `9` 90 %.
pub fn digit_jump(press: crate::ui::keys::KeyPress) -> Option<u8> {
    match press.key {
        crate::ui::keys::Key::Char(digit @ '0'..='9') if !press.control => {
            digit.to_digit(10).and_then(|tenths| u8::try_from(tenths).ok())
        }
        _ => None,
    }
}

/// The header's colour in review: white on magenta, which no live state uses for the whole bar.
pub const REVIEW_HEADER_STYLE: Style = Style::new().fg(Color::White).bg(Color::Magenta);

/// The REVIEW badge.
pub const REVIEW_BADGE_STYLE: Style = Style::new()
    .fg(Color::Black)
    .bg(Color::White)
    .add_modifier(Modifier::BOLD);

/// The review header's two lines. First: the REVIEW badge, that no robot is connected, the file, the
/// position and the transport. Second: the recorded states, as words after "recorded:" in the header's own
/// colour, never as the live badges (an operator glancing at it must not read ARMED or LINK OK as now).
///
/// The first line fits `width` columns without cutting a word: the file name goes first (the timeline's
/// title shows it too), then "recorded log, no robot connected" shortens to "no robot".
pub fn header_lines(review: &ReviewStatus, snapshot: &UiSnapshot, width: usize) -> [Line<'static>; 2] {
    let name = review.file.file_name().map_or_else(
        || review.file.display().to_string(),
        |name| name.to_string_lossy().into_owned(),
    );
    let transport = if review.paused { "paused" } else { "playing" };
    let speed = if review.speed.is_finite() {
        review.speed
    } else {
        0.0
    };
    let place = format!(
        "{} / {} · {transport} {speed}×",
        clock_text(review.position),
        clock_text(review.duration)
    );
    let badge = " REVIEW ";
    let candidates = [
        format!(" recorded log, no robot connected · {name} · {place}"),
        format!(" recorded log, no robot connected · {place}"),
        format!(" no robot · {place}"),
    ];
    let fits = |text: &String| badge.chars().count() + text.chars().count() <= width;
    let rest = candidates
        .iter()
        .find(|text| fits(text))
        .unwrap_or(&candidates[2])
        .clone();
    let first = Line::from(vec![
        Span::styled(badge, REVIEW_BADGE_STYLE),
        Span::styled(rest, REVIEW_HEADER_STYLE),
    ])
    .style(REVIEW_HEADER_STYLE);
    let arm = match snapshot.agent.arm {
        protocol::ArmState::Armed => "armed",
        protocol::ArmState::EmergencyStopped => "emergency stop",
        protocol::ArmState::Disarmed => "disarmed",
    };
    let link = match snapshot.link.state {
        LinkState::Connected | LinkState::InProcess => "frames arriving",
        LinkState::Connecting => "no frame yet",
        LinkState::Lost => "frames stopped",
        LinkState::ReadOnly => "read-only",
        LinkState::TelemetryOnly => "telemetry only",
    };
    let timeline = if review.timeline_ready {
        ""
    } else {
        " · building the timeline from the whole log…"
    };
    let second = Line::from(Span::styled(
        format!(
            " recorded at {}: robot {arm}, {link}{timeline}",
            clock_text(review.position)
        ),
        REVIEW_HEADER_STYLE.add_modifier(Modifier::ITALIC),
    ))
    .style(REVIEW_HEADER_STYLE);
    [first, second]
}

/// `m:ss.s` (or `h:mm:ss` past an hour) for positions in the header.
fn clock_text(time: Duration) -> String {
    let seconds = time.as_secs();
    if seconds >= 3600 {
        format!("{}:{:02}:{:02}", seconds / 3600, seconds / 60 % 60, seconds % 60)
    } else {
        format!("{}:{:04.1}", seconds / 60, time.as_secs_f64() % 60.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(seconds: f64, kind: TimelineKind) -> TimelineEvent {
        TimelineEvent {
            at: Duration::from_secs_f64(seconds),
            kind,
        }
    }

    #[test]
    fn marks_of_different_kinds_in_one_cell_all_show() {
        let duration = Duration::from_secs(100);
        // A push, a true terrain change, a terrain decision and a gait switch within one cell.
        let events = [
            at(50.0, TimelineKind::TrueTerrain),
            at(50.1, TimelineKind::Push),
            at(50.2, TimelineKind::TerrainChange),
            at(50.3, TimelineKind::GaitSwitch),
            at(50.4, TimelineKind::Push),
        ];
        let cells = place_marks(&events, duration, 21);
        let shown: Vec<(usize, char)> = cells
            .iter()
            .enumerate()
            .filter_map(|(column, cell)| cell.map(|mark| (column, mark_text(&mark))))
            .collect();
        // The push (two of them, shown as 2) keeps its cell; the others take the nearest free ones.
        assert_eq!(shown, vec![(8, 'T'), (9, 'G'), (10, '2'), (11, 'S')]);
        assert_eq!(cells[10].map(|mark| mark.kind), Some(TimelineKind::Push));
    }

    #[test]
    fn a_strip_too_narrow_for_every_mark_says_so() {
        let events = [
            at(0.0, TimelineKind::Fall),
            at(0.0, TimelineKind::Push),
            at(0.0, TimelineKind::GaitSwitch),
        ];
        let cells = place_marks(&events, Duration::from_secs(10), 2);
        assert_eq!(cells[0].map(|mark| mark.kind), Some(TimelineKind::Fall));
        assert_eq!(cells[1].map(|mark| mark.kind), Some(TimelineKind::Push));
        assert!(cells[0].is_some_and(|mark| overflowed(&mark)), "{cells:?}");
        assert_eq!(cells[0].map(|mark| mark_text(&mark)), Some('+'));
    }

    #[test]
    fn the_review_header_names_recorded_states_without_live_badges() {
        let mut snapshot = UiSnapshot::default();
        snapshot.agent.arm = protocol::ArmState::Armed;
        snapshot.link.state = LinkState::Connected;
        let review = ReviewStatus {
            file: PathBuf::from("/logs/walk.mcap"),
            position: Duration::from_millis(83_400),
            duration: Duration::from_secs(300),
            speed: 2.0,
            paused: true,
            timeline_ready: true,
            ..ReviewStatus::default()
        };
        let [first, second] = header_lines(&review, &snapshot, 120);
        let text = |line: &Line| {
            line.spans
                .iter()
                .map(|span| span.content.as_ref())
                .collect::<String>()
        };
        assert_eq!(
            text(&first),
            " REVIEW  recorded log, no robot connected · walk.mcap · 1:23.4 / 5:00.0 · paused 2×"
        );
        assert_eq!(text(&second), " recorded at 1:23.4: robot armed, frames arriving");
        for line in [&first, &second] {
            assert!(!text(line).contains("ARMED") && !text(line).contains("LINK OK"));
            assert_eq!(
                line.style.bg,
                Some(Color::Magenta),
                "the review header has its own colour"
            );
        }
        let building = ReviewStatus {
            timeline_ready: false,
            ..review.clone()
        };
        assert!(
            text(&header_lines(&building, &snapshot, 120)[1])
                .ends_with("building the timeline from the whole log…")
        );
        // At 80 columns the file name goes (the timeline's title has it) and no word is cut.
        let narrow = text(&header_lines(&review, &snapshot, 80)[0]);
        assert_eq!(
            narrow,
            " REVIEW  recorded log, no robot connected · 1:23.4 / 5:00.0 · paused 2×"
        );
    }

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
