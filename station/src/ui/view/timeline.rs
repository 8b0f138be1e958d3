//! The review timeline: the log's notable events as coloured letters along the width, a cursor at the
//! replay position, and the transport state (playing or paused, speed, position).

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph};

use super::style::{DIM_STYLE, clock, timeline_colour};
use crate::ui::review::{ReviewStatus, TimelineKind};

const KINDS: [TimelineKind; 5] = [
    TimelineKind::Fall,
    TimelineKind::EmergencyStop,
    TimelineKind::Demonstration,
    TimelineKind::GaitSwitch,
    TimelineKind::TerrainChange,
];

/// The column of a time along a strip `width` cells wide.
fn column(review: &ReviewStatus, at: std::time::Duration, width: usize) -> usize {
    if review.duration.is_zero() || width == 0 {
        return 0;
    }
    let fraction = (at.as_secs_f64() / review.duration.as_secs_f64()).clamp(0.0, 1.0);
    ((fraction * (width - 1) as f64).round() as usize).min(width - 1)
}

/// Draw the timeline block (5 rows: border, cursor, marks, legend, border).
pub fn render(frame: &mut Frame, area: Rect, review: &ReviewStatus) {
    let name = review
        .file
        .file_name()
        .map_or_else(|| review.file.to_string_lossy(), |name| name.to_string_lossy());
    let transport = if review.paused {
        "‖ paused"
    } else {
        "▶ playing"
    };
    let speed = if review.speed.is_finite() {
        review.speed
    } else {
        0.0
    };
    let title = format!(
        " Review {name} · {transport} {speed}× · {} / {} ",
        clock(review.position),
        clock(review.duration)
    );
    let block = Block::bordered()
        .title(title)
        .border_style(Style::new().fg(Color::Cyan));
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let width = usize::from(inner.width);
    if width == 0 {
        return;
    }

    let mut cells: Vec<Option<TimelineKind>> = vec![None; width];
    for event in &review.events {
        let cell = &mut cells[column(review, event.at, width)];
        if cell.is_none_or(|shown| event.kind.precedence() > shown.precedence()) {
            *cell = Some(event.kind);
        }
    }
    let cursor = column(review, review.position, width);
    let cursor_line = Line::from(vec![
        Span::raw(" ".repeat(cursor)),
        Span::styled("▼", Style::new().fg(Color::White).add_modifier(Modifier::BOLD)),
    ]);
    let marks: Vec<Span> = cells
        .iter()
        .enumerate()
        .map(|(index, cell)| {
            let played = index <= cursor;
            match cell {
                Some(kind) => Span::styled(
                    kind.letter().to_string(),
                    Style::new()
                        .fg(timeline_colour(*kind))
                        .add_modifier(Modifier::BOLD),
                ),
                None if played => Span::styled("━", Style::new().fg(Color::Gray)),
                None => Span::styled("─", DIM_STYLE),
            }
        })
        .collect();
    let mut legend = Vec::new();
    for kind in KINDS {
        legend.push(Span::styled(
            kind.letter().to_string(),
            Style::new().fg(timeline_colour(kind)),
        ));
        legend.push(Span::styled(format!(" {}  ", kind.label()), DIM_STYLE));
    }
    let lines = vec![cursor_line, Line::from(marks), Line::from(legend)];
    frame.render_widget(Paragraph::new(lines), inner);
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn columns_span_the_width_and_clamp() {
        let review = ReviewStatus {
            duration: Duration::from_secs(100),
            ..ReviewStatus::default()
        };
        assert_eq!(column(&review, Duration::ZERO, 11), 0);
        assert_eq!(column(&review, Duration::from_secs(50), 11), 5);
        assert_eq!(column(&review, Duration::from_secs(500), 11), 10);
        assert_eq!(column(&ReviewStatus::default(), Duration::from_secs(5), 11), 0);
    }
}
