//! `logs export`: one topic as JSON lines or CSV, optionally cut to a time window, to a writer or to a file.
//!
//! CSV columns are the record's own three, [`CSV_RECORD_COLUMNS`] (`mcap_sequence` is the MCAP record's
//! sequence, distinct from any `sequence` field of the message), then the message's flattened JSON paths
//! (`sequence`, `imu.accelerometer.x`, arrays as `values.0`) in the order first seen. Every column name is
//! unique: a message path equal to a record column is written as `message.<path>`.

use std::collections::HashMap;
use std::io::Write;
use std::path::Path;

use serde_json::Value;

use super::index::LogIndex;
use super::output::{Overwrite, Staged, check_output};
use crate::error::LogsError;

/// The CSV columns every row starts with: log time, publish time (Unix ns) and the MCAP record's sequence.
pub const CSV_RECORD_COLUMNS: [&str; 3] = ["log_time_ns", "publish_time_ns", "mcap_sequence"];

/// Output format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ExportFormat {
    /// Comma-separated values with a header row.
    Csv,
    /// One JSON object per line: times, sequence and the message.
    JsonLines,
}

impl std::str::FromStr for ExportFormat {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        match text {
            "csv" => Ok(ExportFormat::Csv),
            "jsonl" => Ok(ExportFormat::JsonLines),
            other => Err(format!("export format {other:?}: expected csv or jsonl")),
        }
    }
}

/// A time window in seconds from the start of the log; `None` means open-ended.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Window {
    /// Start, seconds from the first message.
    pub from_s: Option<f64>,
    /// End (exclusive), seconds from the first message.
    pub to_s: Option<f64>,
}

impl Window {
    /// The window as Unix ns `[start, end)` for a log starting at `log_start`.
    pub fn to_unix_ns(self, log_start: u64) -> Result<(u64, u64), LogsError> {
        let from = self.from_s.unwrap_or(0.0);
        let to = self.to_s.unwrap_or(f64::INFINITY);
        if from.is_nan() || to.is_nan() || from < 0.0 || to <= from {
            return Err(LogsError::BadWindow { from, to });
        }
        let offset = |seconds: f64| -> u64 {
            if seconds.is_infinite() {
                u64::MAX
            } else {
                log_start.saturating_add((seconds * 1e9).round() as u64)
            }
        };
        Ok((offset(from), offset(to)))
    }
}

/// Write `topic`'s messages in `window` to `out`; returns the number of rows.
pub fn export(
    path: &Path,
    topic: &str,
    format: ExportFormat,
    window: Window,
    out: &mut dyn Write,
) -> Result<u64, LogsError> {
    let mut index = LogIndex::open(path)?;
    let (start, end) = window.to_unix_ns(index.start_unix_ns())?;
    let messages = index.topic_between(topic, start, end)?;
    let write_error = |source| LogsError::io("write export", "<output>", source);
    match format {
        ExportFormat::JsonLines => {
            for message in &messages {
                let body: Value = message.decode()?;
                let line = serde_json::json!({
                    "log_time_ns": message.log_time_unix_ns,
                    "publish_time_ns": message.publish_time_unix_ns,
                    "sequence": message.sequence,
                    "message": body,
                });
                writeln!(out, "{line}").map_err(write_error)?;
            }
        }
        ExportFormat::Csv => {
            let mut columns: Vec<String> = Vec::new();
            let mut column_of: HashMap<String, usize> = HashMap::new();
            let mut rows: Vec<Vec<(usize, String)>> = Vec::with_capacity(messages.len());
            for message in &messages {
                let body: Value = message.decode()?;
                let mut cells = Vec::new();
                flatten("", &body, &mut |key, value| {
                    let name = if CSV_RECORD_COLUMNS.contains(&key) {
                        format!("message.{key}")
                    } else {
                        key.to_string()
                    };
                    let column = *column_of.entry(name.clone()).or_insert_with(|| {
                        columns.push(name);
                        columns.len() - 1
                    });
                    cells.push((column, value));
                });
                rows.push(cells);
            }
            let mut header: Vec<String> = CSV_RECORD_COLUMNS.iter().map(|name| name.to_string()).collect();
            header.extend(columns.iter().map(|column| csv_field(column)));
            writeln!(out, "{}", header.join(",")).map_err(write_error)?;
            for (message, cells) in messages.iter().zip(rows) {
                let mut line = vec![String::new(); columns.len()];
                for (column, value) in cells {
                    line[column] = value;
                }
                writeln!(
                    out,
                    "{},{},{},{}",
                    message.log_time_unix_ns,
                    message.publish_time_unix_ns,
                    message.sequence,
                    line.join(",")
                )
                .map_err(write_error)?;
            }
        }
    }
    Ok(messages.len() as u64)
}

/// [`export`] into the file `output`, through a temporary file renamed into place once complete; refused
/// like every tool's output (it exists without [`Overwrite::Replace`], or it is the input).
pub fn export_to_file(
    path: &Path,
    topic: &str,
    format: ExportFormat,
    window: Window,
    output: &Path,
    overwrite: Overwrite,
) -> Result<u64, LogsError> {
    check_output(&[path], output, overwrite)?;
    let (staged, file) = Staged::create(output, overwrite)?;
    let mut writer = std::io::BufWriter::new(file);
    let rows = export(path, topic, format, window, &mut writer)?;
    let file = writer
        .into_inner()
        .map_err(|error| LogsError::io("write export", staged.path(), error.into_error()))?;
    file.sync_all()
        .map_err(|source| LogsError::io("fsync export", staged.path(), source))?;
    staged.commit()?;
    Ok(rows)
}

/// Call `emit(path, csv cell)` for every leaf of `value`.
fn flatten(prefix: &str, value: &Value, emit: &mut dyn FnMut(&str, String)) {
    let join = |key: &str| {
        if prefix.is_empty() {
            key.to_string()
        } else {
            format!("{prefix}.{key}")
        }
    };
    match value {
        Value::Object(map) => {
            for (key, inner) in map {
                flatten(&join(key), inner, emit);
            }
        }
        Value::Array(items) => {
            for (position, inner) in items.iter().enumerate() {
                flatten(&join(&position.to_string()), inner, emit);
            }
        }
        Value::Null => emit(prefix, String::new()),
        Value::Bool(flag) => emit(prefix, flag.to_string()),
        Value::Number(number) => emit(prefix, number.to_string()),
        Value::String(text) => emit(prefix, csv_field(text)),
    }
}

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_json_flattens_to_dotted_columns() {
        let value = serde_json::json!({"imu": {"x": 1.5, "y": null}, "list": [1, 2], "name": "a,b"});
        let mut cells = Vec::new();
        flatten("", &value, &mut |key, cell| cells.push((key.to_string(), cell)));
        assert_eq!(
            cells,
            [
                ("imu.x".to_string(), "1.5".to_string()),
                ("imu.y".to_string(), String::new()),
                ("list.0".to_string(), "1".to_string()),
                ("list.1".to_string(), "2".to_string()),
                ("name".to_string(), "\"a,b\"".to_string()),
            ]
        );
    }

    #[test]
    fn windows_must_be_ordered_numbers() {
        let window = Window {
            from_s: Some(1.0),
            to_s: Some(2.5),
        };
        assert_eq!(window.to_unix_ns(100).ok(), Some((1_000_000_100, 2_500_000_100)));
        for (from_s, to_s) in [(Some(2.0), Some(1.0)), (Some(f64::NAN), None), (Some(-1.0), None)] {
            assert!(Window { from_s, to_s }.to_unix_ns(0).is_err());
        }
        assert_eq!(Window::default().to_unix_ns(5).ok(), Some((5, u64::MAX)));
    }
}
