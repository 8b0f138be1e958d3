//! The events panel: the newest events that fit, newest at the bottom, coloured by severity.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph};

use super::style::{DIM_STYLE, clock, severity_style};
use crate::ui::snapshot::UiSnapshot;

/// Draw the panel.
pub fn render(frame: &mut Frame, area: Rect, snapshot: &UiSnapshot) {
    let block = Block::bordered().title(" Events ");
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let events = &snapshot.events;
    let room = usize::from(inner.height);
    let lines: Vec<Line> = events
        .iter()
        .skip(events.len().saturating_sub(room))
        .map(|event| {
            Line::from(vec![
                Span::styled(format!("{} ", clock(event.at)), DIM_STYLE),
                Span::styled(event.text.as_str(), severity_style(event.severity)),
            ])
        })
        .collect();
    if lines.is_empty() {
        frame.render_widget(Paragraph::new(Span::styled("no events yet", DIM_STYLE)), inner);
    } else {
        frame.render_widget(Paragraph::new(lines), inner);
    }
}
