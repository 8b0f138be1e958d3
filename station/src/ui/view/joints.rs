//! The joint table (toggled with `j` in place of the pad and pose panels): every joint's measured
//! position, stiffness, current and temperature from the last frame, hottest first, each row marked and
//! coloured by the robot core's heat level of that joint (`✓` normal, `▲` hot, `✖` very hot or critical).
//! Rows that do not fit are counted in the title, so a short terminal does not hide that there are more.
//! Above the rows, the foot pressure: each foot's load (kg) and front share, and the left/right split as
//! a bar in the pose panel's colours (left cyan, right magenta).

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph};

use super::fit::fit_lines;
use super::style::DIM_STYLE;
use crate::ui::alerts::heat_alert;
use crate::ui::joints::{FootLoad, JointRow, left_share};
use crate::ui::snapshot::UiSnapshot;

/// Foot pressure above the table: each foot's load and front share, and a bar of the left foot's share
/// of the weight (`L ███░░░ R`), so single and double support read at a glance.
fn feet_lines(snapshot: &UiSnapshot, width: usize) -> Vec<Line<'static>> {
    let Some(fsr) = &snapshot.feet else {
        return vec![Line::from(Span::styled("feet: no pressure readings", DIM_STYLE))];
    };
    let foot = |name: &str, pressure: &protocol::FootPressure| {
        let load = FootLoad::of(pressure);
        let front = load.front_share.map_or_else(
            || "in the air".to_owned(),
            |share| format!("front {:.0} %", share * 100.0),
        );
        format!("{name} {:.2} kg {front}", load.total_kg)
    };
    let summary = format!("feet  {}  ·  {}", foot("L", &fsr.left), foot("R", &fsr.right));
    let bar_width = width.saturating_sub(4).min(40);
    let bar = match left_share(fsr) {
        Some(share) => {
            let left = ((share * bar_width as f32).round() as usize).min(bar_width);
            vec![
                Span::raw("L "),
                Span::styled("█".repeat(left), Style::new().fg(Color::Cyan)),
                Span::styled("█".repeat(bar_width - left), Style::new().fg(Color::Magenta)),
                Span::raw(" R"),
            ]
        }
        None => vec![Span::styled("neither foot on the ground", DIM_STYLE)],
    };
    vec![Line::from(summary), Line::from(bar)]
}

/// Draw the table.
pub fn render(frame: &mut Frame, area: Rect, snapshot: &UiSnapshot) {
    let Some(readings) = &snapshot.joints else {
        let block = Block::bordered().title(" Joints ");
        let inner = block.inner(area);
        frame.render_widget(block, area);
        frame.render_widget(
            Paragraph::new(Span::styled("no joint readings yet", DIM_STYLE)),
            inner,
        );
        return;
    };
    let mut rows: Vec<JointRow> = readings.rows().collect();
    // Hottest first: the rows that matter stay on a short screen.
    rows.sort_by(|a, b| b.heat.cmp(&a.heat).then(b.temperature.total_cmp(&a.temperature)));
    let feet = feet_lines(snapshot, usize::from(area.width.saturating_sub(2)));
    let room = usize::from(area.height.saturating_sub(3)).saturating_sub(feet.len());
    let hidden = rows.len().saturating_sub(room);
    let title = if hidden > 0 {
        format!(" Joints, hottest first (↓{hidden} more) ")
    } else {
        " Joints, hottest first ".to_owned()
    };
    let block = Block::bordered().title(title);
    let inner = block.inner(area);
    frame.render_widget(block, area);
    // 40 columns hold every column; narrower, the current goes (the temperature is what heats).
    let with_current = inner.width >= 40;
    let header = if with_current {
        "  joint            pos°  stf cur A temp°"
    } else {
        "  joint            pos°  stf temp°"
    };
    let mut lines = feet;
    lines.push(Line::from(Span::styled(header, DIM_STYLE)));
    for row in rows.iter().take(room) {
        let level = heat_alert(row.heat);
        let current = if with_current {
            format!("{:>5.2} ", row.current)
        } else {
            String::new()
        };
        lines.push(Line::from(vec![
            Span::styled(format!("{} ", level.symbol()), level.style()),
            Span::raw(format!(
                "{:<14} {:>+6.1} {:>4.2} {current}",
                row.joint.name(),
                row.position.to_degrees(),
                row.stiffness,
            )),
            Span::styled(format!("{:>5.1}", row.temperature), level.style()),
        ]));
    }
    frame.render_widget(Paragraph::new(fit_lines(lines, inner.width)), inner);
}
