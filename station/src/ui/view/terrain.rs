//! The terrain panel: the classifier's estimate with its confidence, the simulator's ground truth (or the
//! operator's terrain label) next to it, and a strip of the recent per-phase decisions (newest on the right) over the truth.

use ratatui::Frame;
use ratatui::layout::Rect;
use ratatui::style::{Color, Modifier, Style};
use ratatui::text::{Line, Span};
use ratatui::widgets::{Block, Paragraph};

use super::fit::fit_lines;
use super::style::{DIM_STYLE, terrain_colour};
use crate::ui::snapshot::UiSnapshot;
use crate::ui::telemetry::TerrainClass;

fn class_span(class: TerrainClass, text: String) -> Span<'static> {
    Span::styled(
        text,
        Style::new()
            .fg(terrain_colour(class))
            .add_modifier(Modifier::BOLD),
    )
}

/// Draw the panel.
pub fn render(frame: &mut Frame, area: Rect, snapshot: &UiSnapshot) {
    let block = Block::bordered().title(" Terrain ");
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let terrain = &snapshot.terrain;

    let estimate = match terrain.estimate {
        Some(estimate) if estimate.confidence.is_finite() => Line::from(vec![
            Span::styled("estimate ", DIM_STYLE),
            class_span(estimate.class, estimate.class.label().to_uppercase()),
            Span::raw(format!(" {:.0}%", estimate.confidence.clamp(0.0, 1.0) * 100.0)),
        ]),
        _ => match &terrain.unavailable {
            // Recognition is off: say why, so `G auto` is not offered for nothing.
            Some(reason) => Line::from(vec![
                Span::styled("estimate ", DIM_STYLE),
                Span::raw(format!("off: {reason}")),
            ]),
            None => Line::from(vec![Span::styled("estimate ", DIM_STYLE), Span::raw("none yet")]),
        },
    };
    // The estimate against a reference: its mark, and the mark with a word where there is room.
    let verdict = |class: TerrainClass, room: bool| match (terrain.estimate, room) {
        (Some(estimate), true) if estimate.class == class => "  ✓ agrees",
        (Some(estimate), false) if estimate.class == class => " ✓",
        (Some(_), true) => "  ✗ differs",
        (Some(_), false) => " ✗",
        (None, _) => "",
    };
    let truth = match (terrain.ground_truth, terrain.operator_label) {
        (Some(class), label) => {
            let mut spans = vec![
                Span::styled("truth    ", DIM_STYLE),
                class_span(class, class.label().to_string()),
            ];
            match label {
                // Both on one line of a narrow panel: the verdict shrinks to its mark.
                Some(label) => {
                    spans.push(Span::raw(verdict(class, false)));
                    spans.push(Span::styled(" label ", DIM_STYLE));
                    spans.push(class_span(label, label.label().to_string()));
                }
                None => spans.push(Span::raw(verdict(class, true))),
            }
            Line::from(spans)
        }
        // On a real robot the operator's label is the only truth there is; it is what training will use.
        (None, Some(label)) => Line::from(vec![
            Span::styled("label    ", DIM_STYLE),
            class_span(label, label.label().to_string()),
            Span::raw(verdict(label, true)),
        ]),
        (None, None) => Line::from(Span::styled("truth    – (real robot)", DIM_STYLE)),
    };

    let prefix = 5;
    let room = usize::from(inner.width).saturating_sub(prefix);
    let shown = terrain.phases.len().min(room);
    let recent = terrain.phases.iter().skip(terrain.phases.len() - shown);
    let mut estimates = vec![Span::styled("est  ", DIM_STYLE)];
    let mut truths = vec![Span::styled("true ", DIM_STYLE)];
    let mut any_truth = false;
    for decision in recent {
        let letter = decision.estimate.letter().to_string();
        estimates.push(Span::styled(
            letter,
            Style::new().fg(terrain_colour(decision.estimate)),
        ));
        match decision.ground_truth {
            Some(class) => {
                any_truth = true;
                truths.push(Span::styled(
                    class.letter().to_string(),
                    Style::new().fg(terrain_colour(class)),
                ));
            }
            None => truths.push(Span::styled("·", DIM_STYLE)),
        }
    }
    let mut lines = vec![
        estimate,
        truth,
        Line::from(Span::styled("per phase, newest right:", DIM_STYLE)),
        Line::from(estimates),
    ];
    if any_truth {
        lines.push(Line::from(truths));
    }
    if terrain.phases.is_empty() {
        lines.truncate(3);
        lines.push(Line::from(Span::styled("no decisions yet", DIM_STYLE)));
    }
    // An uncalibrated robot's IMU offsets read as slope; the shipped model expects calibrated readings.
    match terrain.imu_calibrated {
        Some(true) => lines.push(Line::from(Span::styled("imu  calibrated", DIM_STYLE))),
        Some(false) => lines.push(Line::from(vec![
            Span::styled("imu  ", DIM_STYLE),
            Span::styled("RAW", Style::new().fg(Color::Yellow).add_modifier(Modifier::BOLD)),
            Span::raw(": calibrate-imu"),
        ])),
        None => {}
    }
    frame.render_widget(Paragraph::new(fit_lines(lines, inner.width)), inner);
}
