//! The chart functions. Each checks its data, computes padded ranges, draws with plotters' bitmap
//! backend and maps every plotters error to a [`PlotError`] naming the file.

use std::ops::Range;
use std::path::Path;

use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::font::{FAMILY, ensure_font};
use super::{Bar, BoxGroup, CategorySeries, ChartLabels, ErrorSeries, Panel, PlotError, Series};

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

/// The least room on the right of a chart for its legend, px: legends never cover the data.
const LEGEND_WIDTH: u32 = 190;

/// Room for a legend with these entries: wide enough for the longest (about 7 px a character at the
/// legend's 13 px font), within a third of the chart.
fn legend_width<'a>(labels: impl IntoIterator<Item = &'a str>) -> u32 {
    let longest = labels
        .into_iter()
        .map(|label| label.chars().count())
        .max()
        .unwrap_or(0);
    (longest as u32 * 7 + 44).clamp(LEGEND_WIDTH, WIDTH / 3)
}

/// A tick label with as many decimals as the axis's span needs, the same on every tick of the axis, and
/// never `-0`: `5`, `0.25`, `-1.5`, `0.0`.
pub(crate) fn tick_label(value: f64, span: f64) -> String {
    let decimals = if span >= 10.0 {
        0
    } else if span >= 1.0 {
        1
    } else if span >= 0.1 {
        2
    } else {
        3
    };
    let text = format!("{value:.decimals$}");
    match text.strip_prefix('-') {
        // `-0.00`: a value that rounds to zero is zero.
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_owned(),
        _ => text,
    }
}

/// How a legend entry is marked.
#[derive(Clone, Copy)]
enum Mark {
    Line,
    Dot,
    Block,
}

/// Draw a legend in the `strip` px at the right of `area`, outside the plotting area.
fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    strip: u32,
    entries: &[(String, RGBColor, Mark)],
    notes: &[&str],
    path: &Path,
) -> Result<(), PlotError> {
    let (width, _) = area.dim_in_pixel();
    let left = width.saturating_sub(strip) as i32 + 12;
    let mut y = 48;
    for (label, colour, mark) in entries {
        let drawn = match mark {
            Mark::Line => area.draw(&PathElement::new(
                vec![(left, y), (left + 20, y)],
                colour.stroke_width(3),
            )),
            Mark::Dot => area.draw(&Circle::new((left + 10, y), 4, colour.filled())),
            Mark::Block => area.draw(&Rectangle::new(
                [(left + 2, y - 6), (left + 18, y + 6)],
                colour.mix(0.8).filled(),
            )),
        };
        drawn.map_err(drawing(path))?;
        area.draw(&Text::new(label.clone(), (left + 26, y - 7), (FAMILY, 13)))
            .map_err(drawing(path))?;
        y += 22;
    }
    for note in notes {
        area.draw(&Text::new(
            (*note).to_owned(),
            (left, y - 7),
            (FAMILY, 12).into_font().color(&RGBColor(90, 90, 90)),
        ))
        .map_err(drawing(path))?;
        y += 18;
    }
    Ok(())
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
    let (x_span, y_span) = (x_range.end - x_range.start, y_range.end - y_range.start);
    let legend = series.iter().any(|s| !s.label.is_empty());
    let strip = legend_width(series.iter().map(|s| s.label.as_str()));
    let mut chart = ChartBuilder::on(area)
        .caption(&labels.title, (FAMILY, caption_size))
        .margin(8)
        .margin_right(if legend { strip } else { 8 })
        .x_label_area_size(36)
        .y_label_area_size(56)
        .build_cartesian_2d(x_range, y_range)
        .map_err(drawing(path))?;
    chart
        .configure_mesh()
        .x_desc(labels.x_axis.as_str())
        .y_desc(labels.y_axis.as_str())
        .x_label_formatter(&|x| tick_label(*x, x_span))
        .y_label_formatter(&|y| tick_label(*y, y_span))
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
            .map_err(drawing(path))?;
    }
    if legend {
        let entries: Vec<(String, RGBColor, Mark)> = series
            .iter()
            .enumerate()
            .map(|(index, line)| (line.label.clone(), colour(index), Mark::Line))
            .collect();
        draw_legend(area, strip, &entries, &[], path)?;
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
    right_margin: u32,
) -> Result<
    ChartContext<'area, BitMapBackend<'backend>, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    PlotError,
> {
    let count = names.len();
    let y_span = y_range.end - y_range.start;
    let mut chart = ChartBuilder::on(root)
        .caption(&labels.title, (FAMILY, 22))
        .margin(10)
        .margin_right(right_margin)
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
        .y_label_formatter(&|y| tick_label(*y, y_span))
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
    let mut chart = categorical_chart(&root, path, labels, &names, y_range, 10)?;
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

/// Boxes of at most this many values also show every value.
pub const SHOW_EVERY_POINT: usize = 30;

/// One box per group: quartile box, median line, whiskers at 1.5 IQR, outliers as dots (every value as a
/// dot for a box of up to [`SHOW_EVERY_POINT`] values), and the count of values under each box.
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
    // From zero: a distance's spread must not be magnified into a difference.
    let y_range = padded(groups.iter().flat_map(|g| g.values.iter().copied()), true);
    // Every box says how many values it summarises.
    let named: Vec<String> = groups
        .iter()
        .map(|g| format!("{} (n = {})", g.label, g.values.len()))
        .collect();
    let names: Vec<&str> = named.iter().map(String::as_str).collect();
    let mut chart = categorical_chart(&root, path, labels, &names, y_range, 10)?;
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
        if sorted.len() <= SHOW_EVERY_POINT {
            // A small box hides how few values it has: draw each one, spread a little sideways so equal
            // values stay countable.
            chart
                .draw_series(sorted.iter().enumerate().map(|(rank, v)| {
                    let spread = (rank as f64 / sorted.len().max(2) as f64 - 0.5) * 0.3;
                    Circle::new((x + spread, *v), 4, BLACK.filled())
                }))
                .map_err(drawing(path))?;
        } else {
            chart
                .draw_series(
                    sorted
                        .iter()
                        .filter(|v| **v < low || **v > high)
                        .map(|v| Circle::new((x, *v), 3, BLACK.filled())),
                )
                .map_err(drawing(path))?;
        }
    }
    root.present().map_err(drawing(path))
}

/// Points from fewer samples than this are drawn hollow.
pub const FEW_SAMPLES: u64 = 10;

/// Discrete categories (phases, bins) as bars side by side, one colour per series, on a fixed `y_range`
/// (a rate from 0 to 100 %, not the data's extent): never lines joining categories that have no order
/// between them. A missing value (`None`) leaves its slot empty.
pub fn category_bars(
    path: &Path,
    labels: &ChartLabels,
    categories: &[String],
    series: &[CategorySeries],
    y_range: Range<f64>,
) -> Result<(), PlotError> {
    if categories.is_empty() || series.is_empty() {
        return Err(PlotError::Empty {
            path: path.to_owned(),
            what: "the categories".to_owned(),
        });
    }
    for set in series {
        check_finite(
            path,
            &format!("series {:?}", set.label),
            set.values.iter().flatten().copied(),
        )?;
    }
    ensure_font(path)?;
    let root = BitMapBackend::new(path, (WIDTH, HEIGHT)).into_drawing_area();
    root.fill(&WHITE).map_err(drawing(path))?;
    let names: Vec<&str> = categories.iter().map(String::as_str).collect();
    let strip = legend_width(series.iter().map(|s| s.label.as_str()));
    let mut chart = categorical_chart(&root, path, labels, &names, y_range, strip)?;
    let width = 0.8 / series.len() as f64;
    for (index, set) in series.iter().enumerate() {
        let style = colour(index);
        let offset = -0.4 + width * index as f64;
        chart
            .draw_series(set.values.iter().enumerate().filter_map(|(slot, value)| {
                let x = slot as f64 + offset;
                value.map(|value| {
                    Rectangle::new([(x, 0.0), (x + width * 0.9, value)], style.mix(0.85).filled())
                })
            }))
            .map_err(drawing(path))?;
    }
    let entries: Vec<(String, RGBColor, Mark)> = series
        .iter()
        .enumerate()
        .map(|(index, set)| (set.label.clone(), colour(index), Mark::Block))
        .collect();
    draw_legend(&root, strip, &entries, &[], path)?;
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
    let (x_span, y_span) = (x_range.end - x_range.start, y_range.end - y_range.start);
    let entries: Vec<(String, RGBColor, Mark)> = series
        .iter()
        .enumerate()
        .map(|(index, set)| {
            let total: u64 = set.points.iter().filter_map(|p| p.samples).sum();
            let label = if total > 0 {
                format!("{} (n = {total})", set.label)
            } else {
                set.label.clone()
            };
            (label, colour(index), Mark::Dot)
        })
        .collect();
    let strip = legend_width(entries.iter().map(|(label, _, _)| label.as_str()));
    let mut chart = ChartBuilder::on(&root)
        .caption(&labels.title, (FAMILY, 22))
        .margin(10)
        .margin_right(strip)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x_range, y_range)
        .map_err(drawing(path))?;
    chart
        .configure_mesh()
        .x_desc(labels.x_axis.as_str())
        .y_desc(labels.y_axis.as_str())
        .x_label_formatter(&|x| tick_label(*x, x_span))
        .y_label_formatter(&|y| tick_label(*y, y_span))
        .label_style((FAMILY, 14))
        .draw()
        .map_err(drawing(path))?;
    // Series that share x values are set a little apart, so one never hides another.
    let dodge = x_span / 250.0;
    let middle = (series.len() as f64 - 1.0) / 2.0;
    for (index, set) in series.iter().enumerate() {
        let style = colour(index);
        let shift = (index as f64 - middle) * dodge;
        chart
            .draw_series(set.points.iter().map(|p| {
                PathElement::new(
                    vec![(p.x + shift, p.low), (p.x + shift, p.high)],
                    style.mix(0.7).stroke_width(1),
                )
            }))
            .map_err(drawing(path))?;
        // A point from few samples is hollow: one sample must not look like two thousand.
        chart
            .draw_series(set.points.iter().map(|p| {
                let few = p.samples.is_some_and(|count| count < FEW_SAMPLES);
                let shape = if few {
                    style.stroke_width(2)
                } else {
                    style.filled()
                };
                Circle::new((p.x + shift, p.y), 3, shape)
            }))
            .map_err(drawing(path))?;
    }
    let few = format!("hollow: fewer than {FEW_SAMPLES} samples");
    let notes: Vec<&str> = if series
        .iter()
        .any(|s| s.points.iter().any(|p| p.samples.is_some()))
    {
        vec![few.as_str()]
    } else {
        Vec::new()
    };
    draw_legend(&root, strip, &entries, &notes, path)?;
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
                        samples: Some(3),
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
    fn tick_labels_have_no_float_noise_and_no_negative_zero() {
        assert_eq!(tick_label(5.0, 10.0), "5");
        assert_eq!(tick_label(-0.0001, 1.0), "0.0");
        assert_eq!(tick_label(0.25, 0.5), "0.25");
        assert_eq!(tick_label(1.3, 1.4), "1.3");
        assert_eq!(tick_label(95.0, 100.0), "95");
        assert_eq!(tick_label(-1.5, 4.0), "-1.5");
    }

    #[test]
    fn category_bars_need_categories_and_write_a_png() {
        let labels = ChartLabels::default();
        let path = temporary("categories.png");
        assert!(matches!(
            category_bars(&path, &labels, &[], &[], 0.0..100.0),
            Err(PlotError::Empty { .. })
        ));
        let series = [CategorySeries {
            label: "a".to_owned(),
            values: vec![Some(50.0), None],
        }];
        let categories = ["1".to_owned(), "2".to_owned()];
        assert!(category_bars(&path, &labels, &categories, &series, 0.0..100.0).is_ok());
        let _ = std::fs::remove_file(&path);
    }

    #[test]
    fn quartiles_match_a_hand_computation() {
        let (low, q1, median, q3, high) = quartiles(&[1.0, 2.0, 3.0, 4.0, 100.0]);
        assert_eq!((q1, median, q3), (2.0, 3.0, 4.0));
        assert_eq!((low, high), (1.0, 4.0));
    }
}
