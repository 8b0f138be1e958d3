//! The gait panel: the program and gait database entry in use, automatic or forced selection, the phase
//! within the walk period as a gauge, and the last switches with their reasons.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Gauge, Paragraph};

use super::fit::fit_lines;
use super::style::{DIM_STYLE, clock};
use crate::ui::snapshot::UiSnapshot;
use crate::ui::telemetry::{GaitSelection, SwitchReason, gait_label, period_fraction, program_label};

/// Draw the panel.
pub fn render(frame: &mut Frame, area: Rect, snapshot: &UiSnapshot) {
    let block = Block::bordered().title(" Gait ");
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let gait = &snapshot.gait;
    let [top, gauge_area, switches_area] =
        Layout::vertical([Constraint::Length(3), Constraint::Length(1), Constraint::Min(0)]).areas(inner);

    let selection = match gait.selection {
        GaitSelection::Automatic => Span::raw("automatic"),
        GaitSelection::Forced(tag) => Span::styled(
            format!("FORCED {}", gait_label(tag)),
            Style::new().fg(Color::Yellow).add_modifier(Modifier::BOLD),
        ),
    };
    let detail = if gait.entry_detail.is_empty() {
        "–"
    } else {
        gait.entry_detail.as_str()
    };
    let lines = vec![
        Line::from(vec![
            Span::styled("program ", DIM_STYLE),
            Span::raw(program_label(snapshot.agent.program)),
            Span::styled(" entry ", DIM_STYLE),
            Span::styled(gait_label(gait.entry), Style::new().add_modifier(Modifier::BOLD)),
        ]),
        Line::from(vec![Span::styled("db      ", DIM_STYLE), Span::raw(detail)]),
        Line::from(vec![Span::styled("select  ", DIM_STYLE), selection]),
    ];
    frame.render_widget(Paragraph::new(fit_lines(lines, top.width)), top);

    match gait
        .phase
        .as_ref()
        .and_then(|phase| period_fraction(phase).map(|ratio| (phase, ratio)))
    {
        Some((phase, ratio)) => {
            let label = format!(
                "phase {}/{} · period {}",
                phase.index + 1,
                phase.phase_count,
                phase.cycle
            );
            let gauge = Gauge::default()
                .ratio(ratio)
                .label(label)
                .gauge_style(Style::new().fg(Color::Blue).bg(Color::Black));
            frame.render_widget(gauge, gauge_area);
        }
        None => frame.render_widget(Paragraph::new(Span::styled("not walking", DIM_STYLE)), gauge_area),
    }

    let room = usize::from(switches_area.height);
    let mut lines: Vec<Line> = Vec::with_capacity(room);
    if room > 0 {
        lines.push(Line::from(Span::styled("last switches:", DIM_STYLE)));
    }
    for switch in gait.switches.iter().rev().take(room.saturating_sub(1)) {
        let reason = match switch.reason {
            SwitchReason::Operator => "operator".to_string(),
            SwitchReason::Automatic => "terrain recognition".to_string(),
            SwitchReason::Terrain { estimate, confidence } => {
                format!(
                    "terrain {} {:.0}%",
                    estimate.label(),
                    confidence.clamp(0.0, 1.0) * 100.0
                )
            }
        };
        lines.push(Line::from(vec![
            Span::styled(format!("{} ", clock(switch.at)), DIM_STYLE),
            Span::raw(format!("{}→{} ", gait_label(switch.from), gait_label(switch.to))),
            Span::styled(reason, DIM_STYLE),
        ]));
    }
    if gait.switches.is_empty() && room > 1 {
        lines.push(Line::from(Span::styled("none yet", DIM_STYLE)));
    }
    frame.render_widget(
        Paragraph::new(fit_lines(lines, switches_area.width)),
        switches_area,
    );
}
