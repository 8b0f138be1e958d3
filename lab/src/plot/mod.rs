//! Small PNG charts for the project's figures: line charts (single or in panels), bar charts, box plots
//! and scatter plots with error bars, drawn with plotters' bitmap backend.
//!
//! Text is rendered with DejaVu Sans, embedded in the binary (`station/assets/fonts`) and registered once
//! per process, so no font package is needed. A font that does not load, empty or non-finite data, or an
//! unwritable file is a [`PlotError`] naming the file, never a panic. This module only draws: the numbers
//! come from the callers.
//!
//! `figures` (tests only) regenerates `docs/figures/sim_signals_*.png` in the source tree; it is a
//! developer's documented run (`cargo test -p nao-lab --release plot::figures -- --ignored`), not part of
//! any binary, which is why it may find `docs/` through `CARGO_MANIFEST_DIR`.

mod charts;
mod font;

#[cfg(test)]
mod figures;

pub use charts::{
    FEW_SAMPLES, SHOW_EVERY_POINT, bar_chart, box_plot, category_bars, line_chart, line_panels,
    scatter_with_bars,
};
pub use font::FONT_NAME;
pub(crate) use font::{FAMILY, ensure_font};

use std::path::PathBuf;

use thiserror::Error;

/// One (x, y) sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Horizontal value.
    pub x: f64,
    /// Vertical value.
    pub y: f64,
}

/// A named line.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend entry.
    pub label: String,
    /// Samples in drawing order.
    pub points: Vec<Point>,
}

/// Title and axis descriptions of one chart.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ChartLabels {
    /// Caption above the chart.
    pub title: String,
    /// Description of the horizontal axis (with unit).
    pub x_axis: String,
    /// Description of the vertical axis (with unit).
    pub y_axis: String,
}

/// One chart of a [`line_panels`] figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Its labels.
    pub labels: ChartLabels,
    /// Its lines.
    pub series: Vec<Series>,
}

/// One bar of a bar chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Bar {
    /// Category name under the bar.
    pub label: String,
    /// Height.
    pub value: f64,
}

/// One box of a box plot: the raw values, summarised as quartiles and whiskers at 1.5 IQR.
#[derive(Debug, Clone, PartialEq)]
pub struct BoxGroup {
    /// Category name under the box.
    pub label: String,
    /// The observations.
    pub values: Vec<f64>,
}

/// One point with an error bar from `low` to `high`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrorPoint {
    /// Horizontal value.
    pub x: f64,
    /// Central value.
    pub y: f64,
    /// Bottom of the bar.
    pub low: f64,
    /// Top of the bar.
    pub high: f64,
    /// How many samples the point summarises, when it summarises any: few are drawn hollow.
    pub samples: Option<u64>,
}

/// A named set of values, one per category of a [`category_bars`] chart (`None`: no value there).
#[derive(Debug, Clone, PartialEq)]
pub struct CategorySeries {
    /// Legend entry.
    pub label: String,
    /// One value per category, in the categories' order.
    pub values: Vec<Option<f64>>,
}

/// A named set of points with error bars.
#[derive(Debug, Clone, PartialEq)]
pub struct ErrorSeries {
    /// Legend entry.
    pub label: String,
    /// The points.
    pub points: Vec<ErrorPoint>,
}

/// Why a chart could not be written.
#[derive(Debug, Error)]
pub enum PlotError {
    /// The embedded font could not be registered.
    #[error("cannot draw {path}: the font {font} did not load ({reason})")]
    Font {
        /// The chart being drawn.
        path: PathBuf,
        /// Which font.
        font: &'static str,
        /// What went wrong.
        reason: String,
    },
    /// Nothing to draw.
    #[error("cannot draw {path}: {what} is empty")]
    Empty {
        /// The chart being drawn.
        path: PathBuf,
        /// Which input.
        what: String,
    },
    /// A NaN or infinite value in the data.
    #[error("cannot draw {path}: {what} holds a non-finite value {value}")]
    NonFinite {
        /// The chart being drawn.
        path: PathBuf,
        /// Which input.
        what: String,
        /// The value.
        value: f64,
    },
    /// plotters failed (e.g. the file cannot be written).
    #[error("cannot draw {path}: {message}")]
    Drawing {
        /// The chart being drawn.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },
}
