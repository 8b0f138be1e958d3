//! Recovery: turn a file a crash left without summary or footer into a valid, indexed, finished one, and
//! say what was lost; and the start-up pass that finds such files from earlier sessions by itself.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::file::{is_finished, require_magic};
use super::output::{Overwrite, check_output};
use super::rewrite::{Contents, write_finished};
use super::scan::scan;
use crate::error::LogsError;
use crate::recorder::is_being_recorded;

/// What `recover` did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecoveryReport {
    /// The damaged file.
    pub input: PathBuf,
    /// The finished copy.
    pub output: PathBuf,
    /// The input already had a summary (it is rewritten anyway).
    pub input_was_finished: bool,
    /// Messages in the copy.
    pub messages_recovered: u64,
    /// Messages per topic in the copy.
    pub per_topic: BTreeMap<String, u64>,
    /// Log time of the last recovered message, Unix ns (0 if none).
    pub last_message_unix_ns: u64,
    /// Bytes after the last complete record: the chunk that was open when the writer stopped.
    pub bytes_lost: u64,
    /// Why reading stopped.
    pub stopped_by: Option<String>,
    /// Size of the copy.
    pub output_bytes: u64,
}

impl std::fmt::Display for RecoveryReport {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            formatter,
            "recovered {} messages from {} into {} ({} bytes lost",
            self.messages_recovered,
            self.input.display(),
            self.output.display(),
            self.bytes_lost
        )?;
        if !self.input_was_finished {
            // The file's own bytes cannot say how long the open chunk was; the flush policy bounds it.
            write!(
                formatter,
                ": the chunk that was open, at most one flush interval of recording"
            )?;
        }
        write!(formatter, ")")?;
        if let Some(reason) = &self.stopped_by {
            write!(formatter, "; reading stopped: {reason}")?;
        }
        Ok(())
    }
}

/// Where `recover` writes when no output is given: `X.recovered.mcap` beside `X.mcap`.
pub fn default_recovery_path(input: &Path) -> PathBuf {
    let stem = input
        .file_stem()
        .map(|stem| stem.to_string_lossy().into_owned())
        .unwrap_or_else(|| "log".into());
    input.with_file_name(format!("{stem}.recovered.mcap"))
}

/// Read every complete record of `input` and write a finished copy to `output`, which must not exist yet
/// (see [`recover_with`]).
pub fn recover(input: &Path, output: &Path) -> Result<RecoveryReport, LogsError> {
    recover_with(input, output, Overwrite::Refuse)
}

/// [`recover`], replacing an existing `output` if `overwrite` says so. The output is never the input, and
/// an input that is not MCAP at all is refused as [`LogsError::NotMcap`] rather than "recovered" empty.
pub fn recover_with(input: &Path, output: &Path, overwrite: Overwrite) -> Result<RecoveryReport, LogsError> {
    check_output(&[input], output, overwrite)?;
    let bytes = std::fs::read(input).map_err(|source| LogsError::io("read log", input, source))?;
    require_magic(input, &bytes)?;
    let input_was_finished = is_finished(input);
    let log = scan(&bytes);
    drop(bytes);
    let output_bytes = write_finished(
        output,
        &Contents {
            schemas: &log.schemas,
            channels: &log.channels,
            messages: &log.messages,
            metadata: &log.metadata,
            attachments: &log.attachments,
        },
        overwrite,
    )?;
    let mut per_topic = BTreeMap::new();
    for message in &log.messages {
        if let Some(channel) = log.channels.get(&message.header.channel_id) {
            *per_topic.entry(channel.topic.clone()).or_insert(0) += 1;
        }
    }
    let last_message_unix_ns = log
        .messages
        .iter()
        .map(|message| message.header.log_time)
        .max()
        .unwrap_or(0);
    Ok(RecoveryReport {
        input: input.to_path_buf(),
        output: output.to_path_buf(),
        input_was_finished,
        messages_recovered: log.messages.len() as u64,
        per_topic,
        last_message_unix_ns,
        bytes_lost: log.total_bytes - log.good_bytes,
        stopped_by: if input_was_finished { None } else { log.stopped_by },
        output_bytes,
    })
}

/// What the start-up pass did, for the station to show.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct StartupRecovery {
    /// Files recovered in place; each original is kept as `X.mcap.unfinished`.
    pub recovered: Vec<RecoveryReport>,
    /// Unfinished files another process is still recording: left alone.
    pub in_use: Vec<PathBuf>,
    /// Files that could not be recovered, with the reason.
    pub failed: Vec<(PathBuf, String)>,
}

impl std::fmt::Display for StartupRecovery {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.recovered.is_empty() && self.failed.is_empty() {
            return write!(formatter, "no unfinished logs");
        }
        for report in &self.recovered {
            writeln!(formatter, "{report}")?;
        }
        for (path, reason) in &self.failed {
            writeln!(formatter, "could not recover {}: {reason}", path.display())?;
        }
        Ok(())
    }
}

/// Find unfinished `*.mcap` files in `directory` (not recursively) and recover each in place: the finished
/// copy takes the original name and the original is kept as `X.mcap.unfinished`, so the next start-up does
/// not see it again. Files being recorded right now are skipped. A missing directory is not an error.
pub fn recover_unfinished_in(directory: &Path) -> Result<StartupRecovery, LogsError> {
    let mut outcome = StartupRecovery::default();
    let entries = match std::fs::read_dir(directory) {
        Ok(entries) => entries,
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => return Ok(outcome),
        Err(source) => return Err(LogsError::io("list log directory", directory, source)),
    };
    let mut candidates: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|entry| entry.path())
        .filter(|path| path.extension().is_some_and(|extension| extension == "mcap"))
        .filter(|path| path.is_file())
        .collect();
    candidates.sort();
    for path in candidates {
        if is_finished(&path) {
            continue;
        }
        if is_being_recorded(&path) {
            outcome.in_use.push(path);
            continue;
        }
        match recover_in_place(&path) {
            Ok(report) => outcome.recovered.push(report),
            Err(error) => outcome.failed.push((path, error.to_string())),
        }
    }
    Ok(outcome)
}

/// Keep the original under a name nothing else uses, then write the finished copy under the original
/// name; if that fails, the original goes back where it was.
fn recover_in_place(path: &Path) -> Result<RecoveryReport, LogsError> {
    let kept = unused_name(path, ".unfinished");
    std::fs::rename(path, &kept).map_err(|source| LogsError::io("keep unfinished original", path, source))?;
    match recover_with(&kept, path, Overwrite::Refuse) {
        Ok(mut report) => {
            report.input = kept;
            report.output = path.to_path_buf();
            Ok(report)
        }
        Err(error) => {
            let _ = std::fs::rename(&kept, path);
            Err(error)
        }
    }
}

/// `path` + `suffix`, or with `.1`, `.2`, … after it if that exists (an earlier start-up's copy).
fn unused_name(path: &Path, suffix: &str) -> PathBuf {
    let mut name = path.as_os_str().to_os_string();
    name.push(suffix);
    let first = PathBuf::from(&name);
    let mut candidate = first.clone();
    let mut attempt = 0_u32;
    while std::fs::symlink_metadata(&candidate).is_ok() {
        attempt += 1;
        candidate = PathBuf::from(format!("{}.{attempt}", first.display()));
    }
    candidate
}
