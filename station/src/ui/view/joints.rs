//! The joint table (toggled with `j` in place of the pad and pose panels): every joint's measured
//! position, stiffness, current and temperature from the last frame, hottest first, each row marked and
//! coloured by the robot core's heat level of that joint (`✓` normal, `▲` hot, `✖` very hot or critical).
//! Rows that do not fit are counted in the title, so a short terminal does not hide that there are more.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph};

use super::fit::fit_lines;
use super::style::DIM_STYLE;
use crate::ui::alerts::heat_alert;
use crate::ui::joints::JointRow;
use crate::ui::snapshot::UiSnapshot;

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
    let room = usize::from(area.height.saturating_sub(3));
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
    let mut lines = vec![Line::from(Span::styled(header, DIM_STYLE))];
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
