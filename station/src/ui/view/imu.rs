//! The IMU panel: the selected classifier signal and the others of its group (roll and pitch, the two
//! rates, the horizontal accelerations, the vertical one) side by side over the last few seconds, on the
//! group's fixed, labelled scale in the Pose panel's units (degrees), with each one's latest value; the
//! operator steps through the seven signals with the next-signal key.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType, Paragraph};

use super::fit::{ellipsize, fit_line};
use super::style::DIM_STYLE;
use crate::ui::imu::{IMU_HISTORY_CAPACITY, ImuGroup, ImuSignal};
use crate::ui::snapshot::UiSnapshot;
use crate::ui::state::UiState;

/// One charted signal: which, its colour, its points (sample index, value in the group's unit).
type Series = (ImuSignal, Color, Vec<(f64, f64)>);

/// Each signal of a group in its own colour, in the group's order.
const SERIES_COLOURS: [Color; 2] = [Color::Cyan, Color::Magenta];

/// A scale label without float noise: `+20°`, `0`, `-120°/s`.
fn scale_label(value: f64, unit: &str) -> String {
    if value == 0.0 {
        "0".to_owned()
    } else {
        format!("{value:+.0}{unit}")
    }
}

/// Draw the panel.
pub fn render(frame: &mut Frame, area: Rect, state: &UiState, snapshot: &UiSnapshot) {
    let selected = state.signal();
    let group = ImuGroup::of(selected);
    let [low, high] = group.range();
    let title = format!(
        " IMU {} [{}/{}] ({}) {} ",
        selected.label(),
        selected.index() + 1,
        ImuSignal::ALL.len(),
        state.bindings().next_signal,
        group.label(),
    );
    let block = Block::bordered().title(ellipsize(&title, usize::from(area.width.saturating_sub(2))));
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let [chart_area, value_area] = Layout::vertical([Constraint::Min(1), Constraint::Length(1)]).areas(inner);

    if snapshot.imu.signal(selected).latest().is_none() {
        frame.render_widget(Paragraph::new(Span::styled("no IMU data yet", DIM_STYLE)), inner);
        return;
    }
    let series: Vec<Series> = group
        .signals()
        .iter()
        .zip(SERIES_COLOURS.iter().cycle())
        .map(|(signal, colour)| {
            let history = snapshot.imu.signal(*signal);
            let offset = IMU_HISTORY_CAPACITY - history.len();
            let points = history
                .iter()
                .enumerate()
                // Off-scale values are drawn at the edge (and the legend says so), never outside the box.
                .map(|(index, value)| ((offset + index) as f64, group.display(value).clamp(low, high)))
                .collect();
            (*signal, *colour, points)
        })
        .collect();
    // The selected signal last, so it is drawn on top of the others.
    let mut order: Vec<usize> = (0..series.len()).collect();
    order.sort_by_key(|index| series[*index].0 == selected);
    let datasets = order
        .iter()
        .map(|index| {
            let (_, colour, points) = &series[*index];
            Dataset::default()
                .marker(Marker::Braille)
                .graph_type(GraphType::Line)
                .style(Style::new().fg(*colour))
                .data(points)
        })
        .collect();
    let unit = group.unit();
    let chart = Chart::new(datasets)
        .x_axis(Axis::default().bounds([0.0, (IMU_HISTORY_CAPACITY - 1) as f64]))
        .y_axis(
            Axis::default()
                .bounds([low, high])
                .labels(vec![
                    scale_label(low, unit),
                    scale_label((low + high) / 2.0, unit),
                    scale_label(high, unit),
                ])
                .style(DIM_STYLE),
        );
    frame.render_widget(chart, chart_area);
    let mut legend = Vec::new();
    for (signal, colour, _) in &series {
        let Some(latest) = snapshot.imu.signal(*signal).latest() else {
            continue;
        };
        // Anything that rounds to ±0.0 reads +0.0.
        let value = Some(group.display(latest))
            .filter(|value| value.abs() >= 0.05)
            .unwrap_or(0.0);
        let off_scale = if value < low || value > high {
            " off scale"
        } else {
            ""
        };
        let mut style = Style::new().fg(*colour);
        if *signal == selected {
            style = style.add_modifier(Modifier::BOLD);
        }
        legend.push(Span::styled(
            format!("{} {:+.1}{unit}{off_scale} ", signal.label(), value),
            style,
        ));
    }
    frame.render_widget(
        Paragraph::new(fit_line(Line::from(legend), usize::from(value_area.width))),
        value_area,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scale_labels_have_units_and_no_float_noise() {
        assert_eq!(scale_label(20.0, "°"), "+20°");
        assert_eq!(scale_label(-120.0, "°/s"), "-120°/s");
        assert_eq!(scale_label(0.0, "°"), "0");
        assert_eq!(scale_label(-10.0, "m/s²"), "-10m/s²");
    }
}
