//! The pad panel: connection and calibration, the deadman, both sticks' tilt drawn on a canvas, and the
//! hip corrections currently applied.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::canvas::{Canvas, Circle, Line as CanvasLine};
use ratatui::widgets::{Block, Paragraph};

use super::fit::fit_lines;
use super::style::DIM_STYLE;
use crate::ui::pad_status::{Deadman, PadConnection};
use crate::ui::snapshot::UiSnapshot;

/// A tilt value fit for drawing: clamped to the stick's travel, zero when not finite.
fn drawable(value: f32) -> f64 {
    if value.is_finite() {
        f64::from(value.clamp(-1.0, 1.0))
    } else {
        0.0
    }
}

fn signed(value: f32) -> String {
    if value.is_finite() {
        format!("{value:+.3}")
    } else {
        "  NaN".to_string()
    }
}

/// Draw the panel.
pub fn render(frame: &mut Frame, area: Rect, snapshot: &UiSnapshot) {
    let block = Block::bordered().title(super::fit::ellipsize(
        " Pad & corrections ",
        usize::from(area.width.saturating_sub(2)),
    ));
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let pad = &snapshot.pad;
    let [status_area, body] = Layout::vertical([Constraint::Length(2), Constraint::Min(0)]).areas(inner);

    let connection = match &pad.connection {
        PadConnection::Disconnected => Span::styled(
            "DISCONNECTED",
            Style::new().fg(Color::Red).add_modifier(Modifier::BOLD),
        ),
        PadConnection::Connected { name } => Span::raw(name.clone()),
    };
    let calibration = if pad.calibrated {
        Span::styled(" calibrated", Style::new().fg(Color::Green))
    } else {
        Span::styled(" NOT CALIBRATED", Style::new().fg(Color::Yellow))
    };
    let deadman = match pad.deadman {
        Deadman::Held => Span::styled(
            "HELD: correcting",
            Style::new()
                .fg(Color::Black)
                .bg(Color::Yellow)
                .add_modifier(Modifier::BOLD),
        ),
        Deadman::Released => Span::raw("released"),
    };
    let status = vec![
        Line::from(vec![Span::styled("pad ", DIM_STYLE), connection, calibration]),
        Line::from(vec![Span::styled("deadman ", DIM_STYLE), deadman]),
    ];
    frame.render_widget(Paragraph::new(fit_lines(status, status_area.width)), status_area);

    // Too narrow for both: the numbers are what the operator needs, the sticks only illustrate them.
    let (canvas_area, numbers_area) = if body.width < 30 {
        (Rect::default(), body)
    } else {
        let [canvas, numbers] =
            Layout::horizontal([Constraint::Percentage(45), Constraint::Percentage(55)]).areas(body);
        (canvas, numbers)
    };
    let tilt = pad.tilt;
    let sticks = [
        (-1.2, drawable(tilt.left_x), drawable(tilt.left_y)),
        (1.2, drawable(tilt.right_x), drawable(tilt.right_y)),
    ];
    let canvas = Canvas::default()
        .marker(Marker::Braille)
        .x_bounds([-2.3, 2.3])
        .y_bounds([-1.15, 1.15])
        .paint(move |context| {
            for (centre, x, y) in sticks {
                context.draw(&Circle::new(centre, 0.0, 1.0, Color::DarkGray));
                context.draw(&CanvasLine::new(centre, 0.0, centre + x, y, Color::Yellow));
                context.draw(&Circle::new(centre + x, y, 0.12, Color::Yellow));
            }
        });
    frame.render_widget(canvas, canvas_area);

    let correction = pad.correction;
    let numbers = vec![
        Line::from(Span::styled("hip corr. rad", DIM_STYLE)),
        Line::from(format!("L roll  {}", signed(correction.left_roll))),
        Line::from(format!("L pitch {}", signed(correction.left_pitch))),
        Line::from(format!("R roll  {}", signed(correction.right_roll))),
        Line::from(format!("R pitch {}", signed(correction.right_pitch))),
        Line::from(Span::styled("ankles = −hips", DIM_STYLE)),
    ];
    frame.render_widget(
        Paragraph::new(fit_lines(numbers, numbers_area.width)),
        numbers_area,
    );
}
