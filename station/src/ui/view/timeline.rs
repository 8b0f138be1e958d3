//! The review timeline: the log's notable events as coloured letters along the width, a cursor at the
//! replay position, and the transport state (playing or paused, speed, position).

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph};

use super::style::{DIM_STYLE, clock, timeline_colour};
use crate::ui::review::{ReviewStatus, TIMELINE_KINDS, mark_text, place_marks, timeline_column};

/// The column of a time along a strip `width` cells wide.
fn column(review: &ReviewStatus, at: std::time::Duration, width: usize) -> usize {
    timeline_column(review.duration, at, width)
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

    // Marks never hide each other: a taken cell sends a mark of another kind to the nearest free one.
    let cells = place_marks(&review.events, review.duration, width);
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
                Some(mark) => Span::styled(
                    mark_text(mark).to_string(),
                    Style::new()
                        .fg(timeline_colour(mark.kind))
                        .add_modifier(Modifier::BOLD),
                ),
                None if played => Span::styled("━", Style::new().fg(Color::Gray)),
                None => Span::styled("─", DIM_STYLE),
            }
        })
        .collect();
    let mut legend = Vec::new();
    for kind in TIMELINE_KINDS {
        legend.push(Span::styled(
            kind.letter().to_string(),
            Style::new().fg(timeline_colour(kind)),
        ));
        legend.push(Span::styled(format!(" {} ", kind.label()), DIM_STYLE));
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
