//! The chart functions. Each checks its data, computes padded ranges, draws with plotters' bitmap
//! backend and maps every plotters error to a [`PlotError`] naming the file.

use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::font::{FAMILY, ensure_font};
use super::{Bar, BoxGroup, ChartLabels, ErrorSeries, Panel, PlotError, Series};

const WIDTH: u32 = 1000;
const HEIGHT: u32 = 600;
const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

fn colour(index: usize) -> RGBColor {
    COLOURS[index % COLOURS.len()]
}

fn drawing<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> PlotError + '_ {
    move |error| PlotError::Drawing {
        path: path.to_owned(),
        message: error.to_string(),
    }
}

fn check_finite(path: &Path, what: &str, values: impl IntoIterator<Item = f64>) -> Result<(), PlotError> {
    match values.into_iter().find(|v| !v.is_finite()) {
        Some(value) => Err(PlotError::NonFinite {
            path: path.to_owned(),
            what: what.to_owned(),
            value,
        }),
        None => Ok(()),
    }
}

fn padded(values: impl IntoIterator<Item = f64>, include_zero: bool) -> Range<f64> {
    let (mut low, mut high) = (f64::INFINITY, f64::NEG_INFINITY);
    for value in values {
        low = low.min(value);
        high = high.max(value);
    }
    if include_zero {
        low = low.min(0.0);
        high = high.max(0.0);
    }
    if !low.is_finite() || !high.is_finite() {
        return 0.0..1.0;
    }
    let span = high - low;
    let pad = if span > 0.0 {
        span * 0.05
    } else {
        low.abs().max(1.0) * 0.1
    };
    (low - pad)..(high + pad)
}

fn draw_lines<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    labels: &ChartLabels,
    series: &[Series],
    path: &Path,
    caption_size: u32,
) -> Result<(), PlotError> {
    let x_range = padded(series.iter().flat_map(|s| s.points.iter().map(|p| p.x)), false);
    let y_range = padded(series.iter().flat_map(|s| s.points.iter().map(|p| p.y)), false);
    let mut chart = ChartBuilder::on(area)
        .caption(&labels.title, (FAMILY, caption_size))
        .margin(8)
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(x_range, y_range)
        .map_err(drawing(path))?;
    chart
        .configure_mesh()
        .x_desc(labels.x_axis.as_str())
        .y_desc(labels.y_axis.as_str())
        .label_style((FAMILY, 13))
        .draw()
        .map_err(drawing(path))?;
    for (index, line) in series.iter().enumerate() {
        let style = colour(index);
        chart
            .draw_series(LineSeries::new(
                line.points.iter().map(|p| (p.x, p.y)),
                style.stroke_width(2),
            ))
            .map_err(drawing(path))?
            .label(line.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], style.stroke_width(2)));
    }
    if series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .label_font((FAMILY, 13))
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .draw()
            .map_err(drawing(path))?;
    }
    Ok(())
}

fn check_series(path: &Path, series: &[Series]) -> Result<(), PlotError> {
    if series.iter().all(|s| s.points.is_empty()) {
        return Err(PlotError::Empty {
            path: path.to_owned(),
            what: "the series".to_owned(),
        });
    }
    for line in series {
        check_finite(
            path,
            &format!("series {:?}", line.label),
            line.points.iter().flat_map(|p| [p.x, p.y]),
        )?;
    }
    Ok(())
}

/// Lines against a common x axis, one colour and legend entry per series.
pub fn line_chart(path: &Path, labels: &ChartLabels, series: &[Series]) -> Result<(), PlotError> {
    check_series(path, series)?;
    ensure_font(path)?;
    let root = BitMapBackend::new(path, (WIDTH, HEIGHT)).into_drawing_area();
    root.fill(&WHITE).map_err(drawing(path))?;
    draw_lines(&root, labels, series, path, 22)?;
    root.present().map_err(drawing(path))
}

/// Several line charts in a grid of `columns` columns under one title (e.g. the 7 IMU signals).
pub fn line_panels(path: &Path, title: &str, panels: &[Panel], columns: usize) -> Result<(), PlotError> {
    if panels.is_empty() {
        return Err(PlotError::Empty {
            path: path.to_owned(),
            what: "the panel list".to_owned(),
        });
    }
    for panel in panels {
        check_series(path, &panel.series)?;
    }
    ensure_font(path)?;
    let columns = columns.clamp(1, panels.len());
    let rows = panels.len().div_ceil(columns);
    let size = (500 * columns as u32, 300 * rows as u32 + 40);
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(drawing(path))?;
    let root = root.titled(title, (FAMILY, 26)).map_err(drawing(path))?;
    let areas = root.split_evenly((rows, columns));
    for (area, panel) in areas.iter().zip(panels) {
        draw_lines(area, &panel.labels, &panel.series, path, 17)?;
    }
    root.present().map_err(drawing(path))
}

/// A chart with one slot per category name along x (at 0, 1, 2, ...), its mesh and labels drawn.
fn categorical_chart<'area, 'backend>(
    root: &'area DrawingArea<BitMapBackend<'backend>, Shift>,
    path: &Path,
    labels: &ChartLabels,
    names: &[&str],
    y_range: Range<f64>,
) -> Result<
    ChartContext<'area, BitMapBackend<'backend>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    PlotError,
> {
    let count = names.len();
    let mut chart = ChartBuilder::on(root)
        .caption(&labels.title, (FAMILY, 22))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5..count as f64 - 0.5, y_range)
        .map_err(drawing(path))?;
    chart
        .configure_mesh()
        .disable_x_mesh()
        .x_labels(count)
        .x_label_formatter(&|x| {
            let index = x.round();
            if (x - index).abs() < 1e-6 && index >= 0.0 {
                names
                    .get(index as usize)
                    .map(|name| (*name).to_owned())
                    .unwrap_or_default()
            } else {
                String::new()
            }
        })
        .x_desc(labels.x_axis.as_str())
        .y_desc(labels.y_axis.as_str())
        .label_style((FAMILY, 14))
        .draw()
        .map_err(drawing(path))?;
    Ok(chart)
}

/// One bar per category, from zero.
pub fn bar_chart(path: &Path, labels: &ChartLabels, bars: &[Bar]) -> Result<(), PlotError> {
    if bars.is_empty() {
        return Err(PlotError::Empty {
            path: path.to_owned(),
            what: "the bar list".to_owned(),
        });
    }
    check_finite(path, "the bars", bars.iter().map(|b| b.value))?;
    ensure_font(path)?;
    let root = BitMapBackend::new(path, (WIDTH, HEIGHT)).into_drawing_area();
    root.fill(&WHITE).map_err(drawing(path))?;
    let y_range = padded(bars.iter().map(|b| b.value), true);
    let names: Vec<&str> = bars.iter().map(|b| b.label.as_str()).collect();
    let mut chart = categorical_chart(&root, path, labels, &names, y_range)?;
    chart
        .draw_series(bars.iter().enumerate().map(|(index, bar)| {
            let x = index as f64;
            Rectangle::new([(x - 0.35, 0.0), (x + 0.35, bar.value)], colour(index).filled())
        }))
        .map_err(drawing(path))?;
    root.present().map_err(drawing(path))
}

/// Quartiles of sorted values: (whisker low, q1, median, q3, whisker high), whiskers at 1.5 IQR.
pub(crate) fn quartiles(sorted: &[f64]) -> (f64, f64, f64, f64, f64) {
    let at = |fraction: f64| {
        let position = fraction * (sorted.len() - 1) as f64;
        let below = position.floor() as usize;
        let above = position.ceil() as usize;
        sorted[below] + (sorted[above] - sorted[below]) * (position - below as f64)
    };
    let (q1, median, q3) = (at(0.25), at(0.5), at(0.75));
    let reach = 1.5 * (q3 - q1);
    let low = sorted.iter().copied().find(|v| *v >= q1 - reach).unwrap_or(q1);
    let high = sorted
        .iter()
        .rev()
        .copied()
        .find(|v| *v <= q3 + reach)
        .unwrap_or(q3);
    (low, q1, median, q3, high)
}

/// One box per group: quartile box, median line, whiskers at 1.5 IQR, outliers as dots.
pub fn box_plot(path: &Path, labels: &ChartLabels, groups: &[BoxGroup]) -> Result<(), PlotError> {
    if groups.is_empty() || groups.iter().any(|g| g.values.is_empty()) {
        return Err(PlotError::Empty {
            path: path.to_owned(),
            what: "a box group".to_owned(),
        });
    }
    for group in groups {
        check_finite(
            path,
            &format!("group {:?}", group.label),
            group.values.iter().copied(),
        )?;
    }
    ensure_font(path)?;
    let root = BitMapBackend::new(path, (WIDTH, HEIGHT)).into_drawing_area();
    root.fill(&WHITE).map_err(drawing(path))?;
    let y_range = padded(groups.iter().flat_map(|g| g.values.iter().copied()), false);
    let names: Vec<&str> = groups.iter().map(|g| g.label.as_str()).collect();
    let mut chart = categorical_chart(&root, path, labels, &names, y_range)?;
    for (index, group) in groups.iter().enumerate() {
        let mut sorted = group.values.clone();
        sorted.sort_by(f64::total_cmp);
        let (low, q1, median, q3, high) = quartiles(&sorted);
        let x = index as f64;
        let style = colour(index);
        let elements: Vec<PathElement<(f64, f64)>> = vec![
            PathElement::new(vec![(x, low), (x, q1)], BLACK.stroke_width(1)),
            PathElement::new(vec![(x, q3), (x, high)], BLACK.stroke_width(1)),
            PathElement::new(vec![(x - 0.15, low), (x + 0.15, low)], BLACK.stroke_width(1)),
            PathElement::new(vec![(x - 0.15, high), (x + 0.15, high)], BLACK.stroke_width(1)),
            PathElement::new(vec![(x - 0.3, median), (x + 0.3, median)], BLACK.stroke_width(3)),
        ];
        chart
            .draw_series(std::iter::once(Rectangle::new(
                [(x - 0.3, q1), (x + 0.3, q3)],
                style.mix(0.5).filled(),
            )))
            .map_err(drawing(path))?;
        chart.draw_series(elements).map_err(drawing(path))?;
        chart
            .draw_series(
                sorted
                    .iter()
                    .filter(|v| **v < low || **v > high)
                    .map(|v| Circle::new((x, *v), 3, BLACK.filled())),
            )
            .map_err(drawing(path))?;
    }
    root.present().map_err(drawing(path))
}

/// Points with vertical error bars, one colour and legend entry per series.
pub fn scatter_with_bars(path: &Path, labels: &ChartLabels, series: &[ErrorSeries]) -> Result<(), PlotError> {
    if series.iter().all(|s| s.points.is_empty()) {
        return Err(PlotError::Empty {
            path: path.to_owned(),
            what: "the series".to_owned(),
        });
    }
    for set in series {
        check_finite(
            path,
            &format!("series {:?}", set.label),
            set.points.iter().flat_map(|p| [p.x, p.y, p.low, p.high]),
        )?;
    }
    ensure_font(path)?;
    let root = BitMapBackend::new(path, (WIDTH, HEIGHT)).into_drawing_area();
    root.fill(&WHITE).map_err(drawing(path))?;
    let x_range = padded(series.iter().flat_map(|s| s.points.iter().map(|p| p.x)), false);
    let y_range = padded(
        series
            .iter()
            .flat_map(|s| s.points.iter().flat_map(|p| [p.low, p.high, p.y])),
        false,
    );
    let mut chart = ChartBuilder::on(&root)
        .caption(&labels.title, (FAMILY, 22))
        .margin(10)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x_range, y_range)
        .map_err(drawing(path))?;
    chart
        .configure_mesh()
        .x_desc(labels.x_axis.as_str())
        .y_desc(labels.y_axis.as_str())
        .label_style((FAMILY, 14))
        .draw()
        .map_err(drawing(path))?;
    for (index, set) in series.iter().enumerate() {
        let style = colour(index);
        chart
            .draw_series(
                set.points
                    .iter()
                    .map(|p| PathElement::new(vec![(p.x, p.low), (p.x, p.high)], style.stroke_width(2))),
            )
            .map_err(drawing(path))?;
        chart
            .draw_series(
                set.points
                    .iter()
                    .map(|p| Circle::new((p.x, p.y), 4, style.filled())),
            )
            .map_err(drawing(path))?
            .label(set.label.as_str())
            .legend(move |(x, y)| Circle::new((x + 8, y), 4, style.filled()));
    }
    chart
        .configure_series_labels()
        .label_font((FAMILY, 13))
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(drawing(path))?;
    root.present().map_err(drawing(path))
}

#[cfg(test)]
mod tests {
    use super::super::{ErrorPoint, Point};
    use super::*;

    fn temporary(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("station-plot-{}-{name}", std::process::id()))
    }

    #[test]
    fn every_chart_kind_writes_a_png_or_names_the_font() {
        let labels = ChartLabels {
            title: "test".to_owned(),
            x_axis: "x (s)".to_owned(),
            y_axis: "y (m)".to_owned(),
        };
        let line = Series {
            label: "sine".to_owned(),
            points: (0..50)
                .map(|i| Point {
                    x: f64::from(i) * 0.1,
                    y: (f64::from(i) * 0.1).sin(),
                })
                .collect(),
        };
        let path = temporary("line.png");
        match line_chart(&path, &labels, std::slice::from_ref(&line)) {
            Ok(()) => {
                let bytes = std::fs::read(&path).unwrap_or_default();
                assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
                let bars = [
                    Bar {
                        label: "a".to_owned(),
                        value: 1.0,
                    },
                    Bar {
                        label: "b".to_owned(),
                        value: -2.0,
                    },
                ];
                assert!(bar_chart(&temporary("bar.png"), &labels, &bars).is_ok());
                let groups = [BoxGroup {
                    label: "g".to_owned(),
                    values: vec![1.0, 2.0, 3.0, 10.0],
                }];
                assert!(box_plot(&temporary("box.png"), &labels, &groups).is_ok());
                let errors = [ErrorSeries {
                    label: "e".to_owned(),
                    points: vec![ErrorPoint {
                        x: 1.0,
                        y: 2.0,
                        low: 1.5,
                        high: 2.5,
                    }],
                }];
                assert!(scatter_with_bars(&temporary("scatter.png"), &labels, &errors).is_ok());
                let panels = [Panel {
                    labels: labels.clone(),
                    series: vec![line.clone()],
                }];
                assert!(line_panels(&temporary("panels.png"), "panels", &panels, 2).is_ok());
            }
            // The font is embedded, so there is no machine on which a chart may fail for want of it.
            Err(error) => panic!("{error}"),
        }
        for name in ["line.png", "bar.png", "box.png", "scatter.png", "panels.png"] {
            let _ = std::fs::remove_file(temporary(name));
        }
    }

    #[test]
    fn bad_data_is_an_error_naming_the_file() {
        let labels = ChartLabels::default();
        let path = temporary("bad.png");
        let nan = Series {
            label: "n".to_owned(),
            points: vec![Point { x: 0.0, y: f64::NAN }],
        };
        let message = line_chart(&path, &labels, &[nan])
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            message.contains("bad.png") && message.contains("NaN"),
            "{message}"
        );
        assert!(matches!(
            bar_chart(&path, &labels, &[]),
            Err(PlotError::Empty { .. })
        ));
        assert!(matches!(
            box_plot(
                &path,
                &labels,
                &[BoxGroup {
                    label: "e".to_owned(),
                    values: vec![]
                }]
            ),
            Err(PlotError::Empty { .. })
        ));
    }

    #[test]
    fn quartiles_match_a_hand_computation() {
        let (low, q1, median, q3, high) = quartiles(&[1.0, 2.0, 3.0, 4.0, 100.0]);
        assert_eq!((q1, median, q3), (2.0, 3.0, 4.0));
        assert_eq!((low, high), (1.0, 4.0));
    }
}
