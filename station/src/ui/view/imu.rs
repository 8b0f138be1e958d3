//! The IMU panel: a chart of the selected classifier signal over the last few seconds, with its latest
//! value; the operator steps through the seven signals with the next-signal key.

use ratatui::Frame;
use ratatui::layout::{Constraint, Layout, Rect};
use ratatui::style::{Color, Style};
use ratatui::symbols::Marker;
use ratatui::text::{Line, Span};
use ratatui::widgets::{Axis, Block, Chart, Dataset, GraphType, Paragraph};

use super::fit::{ellipsize, fit_line};
use super::style::DIM_STYLE;
use crate::ui::imu::{IMU_HISTORY_CAPACITY, ImuSignal};
use crate::ui::snapshot::UiSnapshot;
use crate::ui::state::UiState;

/// The vertical range to chart: the data's extent with a margin, never empty.
fn bounds(values: impl Iterator<Item = f32>) -> [f64; 2] {
    let (low, high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), value| {
        (low.min(f64::from(value)), high.max(f64::from(value)))
    });
    if !low.is_finite() || !high.is_finite() {
        return [-1.0, 1.0];
    }
    // A small floor keeps a constant signal from collapsing the axis without flattening a small one.
    let margin = ((high - low) * 0.1).max(1e-3);
    [low - margin, high + margin]
}

/// Draw the panel.
pub fn render(frame: &mut Frame, area: Rect, state: &UiState, snapshot: &UiSnapshot) {
    let signal = state.signal();
    let history = snapshot.imu.signal(signal);
    let title = format!(
        " IMU {} [{}/{}] ({}) ",
        signal.label(),
        signal.index() + 1,
        ImuSignal::ALL.len(),
        state.bindings().next_signal
    );
    let block = Block::bordered().title(ellipsize(&title, usize::from(area.width.saturating_sub(2))));
    let inner = block.inner(area);
    frame.render_widget(block, area);
    let [chart_area, value_area] = Layout::vertical([Constraint::Min(1), Constraint::Length(1)]).areas(inner);

    let Some(latest) = history.latest() else {
        frame.render_widget(Paragraph::new(Span::styled("no IMU data yet", DIM_STYLE)), inner);
        return;
    };
    let offset = IMU_HISTORY_CAPACITY - history.len();
    let points: Vec<(f64, f64)> = history
        .iter()
        .enumerate()
        .map(|(index, value)| ((offset + index) as f64, f64::from(value)))
        .collect();
    let [low, high] = bounds(history.iter());
    let chart = Chart::new(vec![
        Dataset::default()
            .marker(Marker::Braille)
            .graph_type(GraphType::Line)
            .style(Style::new().fg(Color::Cyan))
            .data(&points),
    ])
    .x_axis(Axis::default().bounds([0.0, (IMU_HISTORY_CAPACITY - 1) as f64]))
    .y_axis(
        Axis::default()
            .bounds([low, high])
            .labels(vec![format!("{low:+.2}"), format!("{high:+.2}")])
            .style(DIM_STYLE),
    );
    frame.render_widget(chart, chart_area);
    let value = Line::from(vec![
        Span::styled("now ", DIM_STYLE),
        Span::raw(format!("{latest:+.3} {}", signal.unit())),
    ]);
    frame.render_widget(
        Paragraph::new(fit_line(value, usize::from(value_area.width))),
        value_area,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bounds_are_never_empty() {
        assert_eq!(bounds(std::iter::empty()), [-1.0, 1.0]);
        let [low, high] = bounds([0.5f32, 0.5].into_iter());
        assert!(low < 0.5 && high > 0.5);
        let [low, high] = bounds([-1.0f32, 1.0].into_iter());
        assert!((low + 1.2).abs() < 1e-9 && (high - 1.2).abs() < 1e-9);
        let [low, high] = bounds([-0.12f32, -0.08].into_iter());
        assert!(
            low > -0.13 && high < -0.07,
            "a small signal fills the chart: {low}..{high}"
        );
    }
}
