//! `logs info`: what a log holds — topics, counts, rates, time span, gaps, events, loaded files — and
//! whether it was finished or needs recovery.
//!
//! A finished file is summarised from its summary and message indexes alone; only chunks that hold events
//! are decompressed, so a million-message file takes well under a second. An unfinished file is scanned.

use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::file::LogFile;
use super::scan::scan;
use crate::error::LogsError;
use crate::event::LogEvent;
use crate::session::utc_string;

/// The schema name of human-readable events.
pub(crate) const EVENT_SCHEMA: &str = "foxglove.Log";
/// Gaps listed per topic (all are counted).
const LISTED_GAPS: usize = 10;

/// A stretch with no message on a topic, much longer than its usual spacing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Gap {
    /// Seconds from the start of the log to the last message before the gap.
    pub after_s: f64,
    /// Length of the gap, seconds.
    pub length_s: f64,
}

/// One topic.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TopicSummary {
    /// Topic name.
    pub topic: String,
    /// Schema name.
    pub schema: String,
    /// Message encoding.
    pub encoding: String,
    /// Messages.
    pub messages: u64,
    /// Mean rate over the topic's own span, Hz.
    pub rate_hz: f64,
    /// First message, seconds from the start of the log.
    pub first_s: f64,
    /// Last message, seconds from the start of the log.
    pub last_s: f64,
    /// Gaps longer than five times the median spacing and 0.1 s (topics of 10+ messages).
    pub gap_count: u64,
    /// The first few gaps.
    pub gaps: Vec<Gap>,
}

/// One `foxglove.Log` event.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EventSummary {
    /// Seconds from the start of the log.
    pub time_s: f64,
    /// Level name.
    pub level: String,
    /// Who.
    pub name: String,
    /// What.
    pub message: String,
}

/// One metadata record.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MetadataEntry {
    /// Record name (`session`, `loaded_file`, `recorder`).
    pub name: String,
    /// Its values.
    pub values: BTreeMap<String, String>,
}

/// One attachment.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AttachmentSummary {
    /// Attachment name.
    pub name: String,
    /// MIME type.
    pub media_type: String,
    /// Size.
    pub bytes: u64,
}

/// What `logs info` reports.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LogInfo {
    /// The file, directory or session name asked for.
    pub path: PathBuf,
    /// The files read: one, or every part of a split session in order.
    pub parts: Vec<PathBuf>,
    /// Has a summary and footer; false means `station logs recover` is needed before sharing.
    pub finished: bool,
    /// Why the file needs recovery, if it does.
    pub needs_recovery: Option<String>,
    /// File size.
    pub bytes: u64,
    /// Messages.
    pub messages: u64,
    /// Chunks.
    pub chunks: u64,
    /// First log time, Unix ns.
    pub start_unix_ns: u64,
    /// Last log time, Unix ns.
    pub end_unix_ns: u64,
    /// First log time, UTC.
    pub start_utc: String,
    /// Last log time, UTC.
    pub end_utc: String,
    /// Seconds from first to last message.
    pub duration_s: f64,
    /// Topics, by name.
    pub topics: Vec<TopicSummary>,
    /// Events in time order.
    pub events: Vec<EventSummary>,
    /// Metadata records in file order.
    pub metadata: Vec<MetadataEntry>,
    /// Attachments in file order.
    pub attachments: Vec<AttachmentSummary>,
}

struct Collected {
    finished: bool,
    needs_recovery: Option<String>,
    bytes: u64,
    chunks: u64,
    /// topic, schema, encoding, log times
    topics: Vec<(String, String, String, Vec<u64>)>,
    events: Vec<(u64, LogEvent)>,
    metadata: Vec<MetadataEntry>,
    attachments: Vec<AttachmentSummary>,
}

/// Summarise the log at `path`, finished or not. A split session (a directory of parts, one of its parts,
/// or the name it was recorded under, [`crate::session_parts`]) is summarised as one log.
pub fn info(path: &Path) -> Result<LogInfo, LogsError> {
    info_of(path, crate::parts::session_parts(path)?)
}

/// Summarise one file only, even if it is a part of a split session.
pub fn info_file(path: &Path) -> Result<LogInfo, LogsError> {
    info_of(path, vec![path.to_path_buf()])
}

fn info_of(path: &Path, parts: Vec<PathBuf>) -> Result<LogInfo, LogsError> {
    let mut merged: Option<Collected> = None;
    for part in &parts {
        let mut collected = match LogFile::open(part) {
            Ok(file) => collect_indexed(file)?,
            Err(LogsError::Unfinished { .. }) => collect_scanned(part)?,
            Err(other) => return Err(other),
        };
        if parts.len() > 1
            && let Some(reason) = collected.needs_recovery.take()
        {
            collected.needs_recovery = Some(format!("{}: {reason}", part.display()));
        }
        merged = Some(match merged {
            None => collected,
            Some(earlier) => merge(earlier, collected),
        });
    }
    let Some(collected) = merged else {
        return Err(LogsError::NotOneSession {
            path: path.to_path_buf(),
            reason: "holds no log".into(),
        });
    };
    let mut summary = summarise(path, collected);
    summary.parts = parts;
    Ok(summary)
}

/// One summary of two consecutive parts: topics joined by name (so a gap across the boundary shows),
/// records repeated in every part listed once.
fn merge(mut earlier: Collected, later: Collected) -> Collected {
    earlier.finished &= later.finished;
    earlier.needs_recovery = match (earlier.needs_recovery, later.needs_recovery) {
        (Some(first), Some(second)) => Some(format!("{first}; {second}")),
        (first, second) => first.or(second),
    };
    earlier.bytes += later.bytes;
    earlier.chunks += later.chunks;
    for (topic, schema, encoding, times) in later.topics {
        match earlier
            .topics
            .iter_mut()
            .find(|known| known.0 == topic && known.1 == schema && known.2 == encoding)
        {
            Some(known) => {
                known.3.extend(times);
                known.3.sort_unstable();
            }
            None => earlier.topics.push((topic, schema, encoding, times)),
        }
    }
    earlier.events.extend(later.events);
    for entry in later.metadata {
        if !earlier.metadata.contains(&entry) {
            earlier.metadata.push(entry);
        }
    }
    for attachment in later.attachments {
        if !earlier.attachments.contains(&attachment) {
            earlier.attachments.push(attachment);
        }
    }
    earlier
}

fn collect_indexed(mut file: LogFile) -> Result<Collected, LogsError> {
    let mut times: BTreeMap<u16, Vec<u64>> = BTreeMap::new();
    let event_channels: Vec<u16> = file
        .summary
        .channels
        .values()
        .filter(|channel| {
            channel
                .schema
                .as_ref()
                .is_some_and(|schema| schema.name == EVENT_SCHEMA)
        })
        .map(|channel| channel.id)
        .collect();
    let mut events = Vec::new();
    let chunk_indexes = file.summary.chunk_indexes.clone();
    for chunk in &chunk_indexes {
        for message_index in file.message_indexes(chunk)? {
            times
                .entry(message_index.channel_id)
                .or_default()
                .extend(message_index.records.iter().map(|entry| entry.log_time));
        }
        if event_channels
            .iter()
            .any(|id| chunk.message_index_offsets.contains_key(id))
        {
            for message in file.chunk_messages(chunk)? {
                if event_channels.contains(&message.header.channel_id)
                    && let Ok(event) = serde_json::from_slice::<LogEvent>(&message.data)
                {
                    events.push((message.header.log_time, event));
                }
            }
        }
    }
    let topics = file
        .summary
        .channels
        .values()
        .map(|channel| {
            let mut channel_times = times.remove(&channel.id).unwrap_or_default();
            channel_times.sort_unstable();
            (
                channel.topic.clone(),
                channel
                    .schema
                    .as_ref()
                    .map(|schema| schema.name.clone())
                    .unwrap_or_default(),
                channel.message_encoding.clone(),
                channel_times,
            )
        })
        .collect();
    let metadata = file
        .metadata()
        .into_iter()
        .map(|record| MetadataEntry {
            name: record.name,
            values: record.metadata,
        })
        .collect();
    let attachments = file
        .summary
        .attachment_indexes
        .iter()
        .map(|index| AttachmentSummary {
            name: index.name.clone(),
            media_type: index.media_type.clone(),
            bytes: index.data_size,
        })
        .collect();
    Ok(Collected {
        finished: true,
        needs_recovery: None,
        bytes: file.bytes,
        chunks: chunk_indexes.len() as u64,
        topics,
        events,
        metadata,
        attachments,
    })
}

fn collect_scanned(path: &Path) -> Result<Collected, LogsError> {
    let bytes = std::fs::read(path).map_err(|source| LogsError::io("read log", path, source))?;
    let log = scan(&bytes);
    let mut times: BTreeMap<u16, Vec<u64>> = BTreeMap::new();
    let mut events = Vec::new();
    for message in &log.messages {
        times
            .entry(message.header.channel_id)
            .or_default()
            .push(message.header.log_time);
        let is_event = log
            .channels
            .get(&message.header.channel_id)
            .and_then(|channel| log.schemas.get(&channel.schema_id))
            .is_some_and(|schema| schema.name == EVENT_SCHEMA);
        if is_event && let Ok(event) = serde_json::from_slice::<LogEvent>(&message.data) {
            events.push((message.header.log_time, event));
        }
    }
    let topics = log
        .channels
        .values()
        .map(|channel| {
            let mut channel_times = times.remove(&channel.id).unwrap_or_default();
            channel_times.sort_unstable();
            (
                channel.topic.clone(),
                log.schemas
                    .get(&channel.schema_id)
                    .map(|schema| schema.name.clone())
                    .unwrap_or_default(),
                channel.message_encoding.clone(),
                channel_times,
            )
        })
        .collect();
    let lost = log.total_bytes - log.good_bytes;
    let reason = format!(
        "no summary: {}; {} bytes after the last complete record",
        log.stopped_by.as_deref().unwrap_or("data ended without a footer"),
        lost
    );
    Ok(Collected {
        finished: false,
        needs_recovery: Some(reason),
        bytes: log.total_bytes,
        chunks: log.chunks,
        topics,
        events,
        metadata: log
            .metadata
            .into_iter()
            .map(|record| MetadataEntry {
                name: record.name,
                values: record.metadata,
            })
            .collect(),
        attachments: log
            .attachments
            .into_iter()
            .map(|attachment| AttachmentSummary {
                name: attachment.name,
                media_type: attachment.media_type,
                bytes: attachment.data.len() as u64,
            })
            .collect(),
    })
}

fn summarise(path: &Path, collected: Collected) -> LogInfo {
    let start = collected
        .topics
        .iter()
        .filter_map(|topic| topic.3.first())
        .min()
        .copied()
        .unwrap_or(0);
    let end = collected
        .topics
        .iter()
        .filter_map(|topic| topic.3.last())
        .max()
        .copied()
        .unwrap_or(0);
    let seconds = |time: u64| time.saturating_sub(start) as f64 / 1e9;
    let mut topics: Vec<TopicSummary> = collected
        .topics
        .iter()
        .map(|(topic, schema, encoding, times)| {
            let (gap_count, gaps) = find_gaps(times);
            let first = times.first().copied().unwrap_or(start);
            let last = times.last().copied().unwrap_or(start);
            let span = (last - first) as f64 / 1e9;
            TopicSummary {
                topic: topic.clone(),
                schema: schema.clone(),
                encoding: encoding.clone(),
                messages: times.len() as u64,
                rate_hz: if span > 0.0 && times.len() > 1 {
                    (times.len() - 1) as f64 / span
                } else {
                    0.0
                },
                first_s: seconds(first),
                last_s: seconds(last),
                gap_count,
                gaps: gaps
                    .into_iter()
                    .map(|(after, length)| Gap {
                        after_s: seconds(after),
                        length_s: length as f64 / 1e9,
                    })
                    .collect(),
            }
        })
        .collect();
    topics.sort_by(|left, right| left.topic.cmp(&right.topic));
    let mut events = collected.events;
    events.sort_by_key(|(time, _)| *time);
    LogInfo {
        path: path.to_path_buf(),
        parts: vec![path.to_path_buf()],
        finished: collected.finished,
        needs_recovery: collected.needs_recovery,
        bytes: collected.bytes,
        messages: topics.iter().map(|topic| topic.messages).sum(),
        chunks: collected.chunks,
        start_unix_ns: start,
        end_unix_ns: end,
        start_utc: utc_string(start),
        end_utc: utc_string(end),
        duration_s: (end - start) as f64 / 1e9,
        topics,
        events: events
            .into_iter()
            .map(|(time, event)| EventSummary {
                time_s: seconds(time),
                level: event.level.label().to_string(),
                name: event.name,
                message: event.message,
            })
            .collect(),
        metadata: collected.metadata,
        attachments: collected.attachments,
    }
}

/// Gaps in sorted times: (time before the gap, length), first few, and how many in all.
fn find_gaps(times: &[u64]) -> (u64, Vec<(u64, u64)>) {
    if times.len() < 10 {
        return (0, Vec::new());
    }
    let mut intervals: Vec<u64> = times.windows(2).map(|pair| pair[1] - pair[0]).collect();
    let middle = intervals.len() / 2;
    let (_, median, _) = intervals.select_nth_unstable(middle);
    let threshold = (*median).saturating_mul(5).max(100_000_000);
    let mut count = 0;
    let mut listed = Vec::new();
    for pair in times.windows(2) {
        let length = pair[1] - pair[0];
        if length > threshold {
            count += 1;
            if listed.len() < LISTED_GAPS {
                listed.push((pair[0], length));
            }
        }
    }
    (count, listed)
}

impl fmt::Display for LogInfo {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(formatter, "file:      {}", self.path.display())?;
        if self.parts.len() > 1 {
            let names: Vec<String> = self
                .parts
                .iter()
                .map(|part| {
                    part.file_name()
                        .map(|name| name.to_string_lossy().into_owned())
                        .unwrap_or_default()
                })
                .collect();
            writeln!(formatter, "parts:     {} ({})", names.len(), names.join(", "))?;
        }
        match &self.needs_recovery {
            None => writeln!(formatter, "status:    finished")?,
            Some(reason) => writeln!(formatter, "status:    NEEDS RECOVERY ({reason})")?,
        }
        writeln!(
            formatter,
            "size:      {} bytes, {} chunks, {} messages",
            self.bytes, self.chunks, self.messages
        )?;
        writeln!(
            formatter,
            "time:      {} .. {} ({:.3} s)",
            self.start_utc, self.end_utc, self.duration_s
        )?;
        writeln!(formatter, "topics:")?;
        for topic in &self.topics {
            writeln!(
                formatter,
                "  {:<28} {:>9} msgs {:>9.2} Hz  {:>9.3}..{:<9.3} s  {} ({})  gaps {}",
                topic.topic,
                topic.messages,
                topic.rate_hz,
                topic.first_s,
                topic.last_s,
                topic.schema,
                topic.encoding,
                topic.gap_count
            )?;
            for gap in &topic.gaps {
                writeln!(
                    formatter,
                    "      gap of {:.3} s after {:.3} s",
                    gap.length_s, gap.after_s
                )?;
            }
        }
        writeln!(formatter, "events:    {}", self.events.len())?;
        for event in &self.events {
            writeln!(
                formatter,
                "  {:>10.3} s  {:<7} {}: {}",
                event.time_s, event.level, event.name, event.message
            )?;
        }
        for entry in &self.metadata {
            let values: Vec<String> = entry
                .values
                .iter()
                .map(|(key, value)| format!("{key}={value}"))
                .collect();
            writeln!(formatter, "metadata:  {} {}", entry.name, values.join(" "))?;
        }
        for attachment in &self.attachments {
            writeln!(
                formatter,
                "attached:  {} ({}, {} bytes)",
                attachment.name, attachment.media_type, attachment.bytes
            )?;
        }
        Ok(())
    }
}
