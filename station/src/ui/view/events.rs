//! The events panel: the newest events that fit, newest at the bottom, coloured by severity and marked
//! with a symbol (`✖` critical, `▲` warning), each wrapped onto as many lines as it needs so nothing is
//! cut. PgUp/PgDn scroll back and forward through the held events; the title says how many are above
//! and below what is shown, so a scrolled-back panel is never mistaken for the latest.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph};

use super::fit::wrap;
use super::style::{DIM_STYLE, clock, severity_style};
use crate::ui::events::Severity;
use crate::ui::snapshot::UiSnapshot;
use crate::ui::state::UiState;

/// The symbol that marks an event's severity without colour.
pub fn severity_symbol(severity: Severity) -> &'static str {
    match severity {
        Severity::Info => " ",
        Severity::Warning => "▲",
        Severity::Critical => "✖",
    }
}

/// Draw the panel.
pub fn render(frame: &mut Frame, area: Rect, state: &UiState, snapshot: &UiSnapshot) {
    let events = &snapshot.events;
    let scroll = state.events_scroll().min(events.len().saturating_sub(1));
    let inner_width = usize::from(area.width.saturating_sub(2));
    let room = usize::from(area.height.saturating_sub(2));
    // "mm:ss.s " and the symbol: continuation lines are indented to the text.
    let prefix = 10;
    let text_width = inner_width.saturating_sub(prefix).max(1);
    let newest_shown = events.len().saturating_sub(1 + scroll);
    // Blocks of lines, newest first, until the panel is full.
    let mut blocks: Vec<Vec<Line>> = Vec::new();
    let mut used = 0;
    let mut oldest_shown = events.len();
    for (index, event) in events.iter().enumerate().rev().skip(scroll) {
        let wrapped = wrap(&event.text, text_width);
        if used > 0 && used + wrapped.len() > room {
            break;
        }
        let style = severity_style(event.severity);
        let mut block: Vec<Line> = Vec::with_capacity(wrapped.len());
        for (number, piece) in wrapped.into_iter().enumerate() {
            let lead = if number == 0 {
                vec![
                    Span::styled(format!("{} ", clock(event.at)), DIM_STYLE),
                    Span::styled(format!("{} ", severity_symbol(event.severity)), style),
                ]
            } else {
                vec![Span::raw(" ".repeat(prefix))]
            };
            let mut spans = lead;
            spans.push(Span::styled(piece, style));
            block.push(Line::from(spans));
        }
        // A single event taller than the panel shows its start.
        block.truncate(room.max(1));
        used += block.len();
        blocks.push(block);
        oldest_shown = index;
        if used >= room {
            break;
        }
    }
    let lines: Vec<Line> = blocks.into_iter().rev().flatten().collect();
    let above = oldest_shown.min(events.len());
    let below = events.len().saturating_sub(newest_shown + 1);
    let mut title = vec![Span::raw(" Events ")];
    if above > 0 {
        title.push(Span::styled(format!("↑{above} "), DIM_STYLE));
    }
    if below > 0 {
        title.push(Span::styled(
            format!("↓{below} newer "),
            Style::new().fg(Color::Yellow).add_modifier(Modifier::BOLD),
        ));
    }
    let block = Block::bordered().title(Line::from(title));
    let inner = block.inner(area);
    frame.render_widget(block, area);
    if lines.is_empty() {
        frame.render_widget(Paragraph::new(Span::styled("no events yet", DIM_STYLE)), inner);
    } else {
        frame.render_widget(Paragraph::new(lines), inner);
    }
}
