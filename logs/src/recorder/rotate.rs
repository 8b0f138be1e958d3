//! Rotation and retention: a long session continues in a new part with no message lost or repeated at
//! the boundary, and old parts are deleted, oldest first, when the session keeps more than it may.
//!
//! Rotation happens on the recorder thread between two messages: the part is finished (its own
//! `recorder` record and summary), the next one is opened and given everything a reader of that part alone
//! needs (the `session` metadata, every metadata record and attachment written so far, every schema and
//! channel), and the message that crossed the limit is its first. The first rotation renames `X.mcap` to
//! `X-part0001.mcap` ([`crate::parts`]).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, McapError, WriteOptions, Writer};

use super::thread::{Channels, RecorderThread};
use super::types::{Retention, Rotation};
use crate::error::LogsError;
use crate::event::{LogEvent, LogLevel};
use crate::parts::part_path;
use crate::topic::Topic;

/// Opens a new part for writing (created, never replacing a file, and locked).
pub(crate) type Opener<W> = Box<dyn Fn(&Path) -> Result<(W, File), LogsError> + Send>;

/// How often (in messages) the thread asks the file system for the part's size between chunk closes.
const SIZE_CHECK_EVERY: u64 = 256;

/// Everything the thread keeps to start the next part.
pub(crate) struct Parts<W> {
    pub(crate) open: Opener<W>,
    pub(crate) write_options: WriteOptions,
    pub(crate) rotation: Rotation,
    pub(crate) retention: Retention,
    /// The path the session was asked for (`X.mcap`).
    pub(crate) session_path: PathBuf,
    /// The `session` record, the same in every part.
    pub(crate) session: Metadata,
    /// Metadata records written since the start (`loaded_file`, …), repeated in every new part.
    pub(crate) metadata: Vec<Metadata>,
    /// Attachments written since the start, repeated in every new part.
    pub(crate) attachments: Vec<Attachment<'static>>,
    /// The part being written, from 1.
    pub(crate) index: u32,
    /// Parts on disk, oldest first, the one being written last.
    pub(crate) on_disk: Vec<PathBuf>,
    /// Parts deleted by retention.
    pub(crate) deleted: Vec<PathBuf>,
    /// Log time of the part's first message.
    pub(crate) part_start: Option<u64>,
    /// The part's size at the last check.
    pub(crate) part_bytes: u64,
    /// Messages written to this part.
    pub(crate) part_messages: u64,
    /// `/events`, for the retention's own events.
    pub(crate) events: Topic<LogEvent>,
    /// The last message of each latched topic ([`Topic::latched`]), by channel key, written again at the
    /// start of every new part.
    pub(crate) latched: BTreeMap<usize, LatchedMessage>,
}

/// A latched topic's last message.
pub(crate) struct LatchedMessage {
    sequence: u32,
    data: Vec<u8>,
}

impl<W> Parts<W> {
    /// Whether a message logged at `log_time` must go into a new part.
    fn due(&self, log_time: u64) -> bool {
        let Some(start) = self.part_start else {
            return false;
        };
        let too_long = self.rotation.max_duration.is_some_and(|limit| {
            log_time.saturating_sub(start) >= u64::try_from(limit.as_nanos()).unwrap_or(u64::MAX)
        });
        let too_big = self
            .rotation
            .max_bytes
            .is_some_and(|limit| self.part_bytes >= limit);
        too_long || too_big
    }
}

impl<W: Write + Seek> RecorderThread<W> {
    /// Start a new part first if the message logged at `log_time` crosses a limit.
    pub(crate) fn rotate_if_due(&mut self, log_time: u64, channels: &mut Channels) -> Result<(), McapError> {
        let due = match &mut self.parts {
            Some(parts) => {
                if parts.part_messages > 0 && parts.part_messages.is_multiple_of(SIZE_CHECK_EVERY) {
                    parts.part_bytes = self
                        .sync_file
                        .as_ref()
                        .and_then(|file| file.metadata().ok())
                        .map_or(parts.part_bytes, |meta| meta.len());
                }
                parts.due(log_time)
            }
            None => false,
        };
        if due {
            self.rotate(log_time, channels)?;
        }
        if let Some(parts) = &mut self.parts {
            parts.part_start.get_or_insert(log_time);
            parts.part_messages += 1;
        }
        Ok(())
    }

    /// Remember a latched topic's message for the parts to come (only when the session may be split).
    pub(crate) fn keep_latched(&mut self, key: usize, sequence: u32, data: &[u8]) {
        if let Some(parts) = &mut self.parts {
            let kept = parts.latched.entry(key).or_insert_with(|| LatchedMessage {
                sequence,
                data: Vec::new(),
            });
            kept.sequence = sequence;
            kept.data.clear();
            kept.data.extend_from_slice(data);
        }
    }

    /// After a chunk closed: the part's size is exact now.
    pub(crate) fn note_part_size(&mut self) {
        let size = self
            .sync_file
            .as_ref()
            .and_then(|file| file.metadata().ok())
            .map(|meta| meta.len());
        if let (Some(parts), Some(size)) = (&mut self.parts, size) {
            parts.part_bytes = size;
        }
    }

    /// Keep a metadata record or attachment for the parts to come.
    pub(crate) fn carry_metadata(&mut self, metadata: &Metadata) {
        if let Some(parts) = &mut self.parts {
            parts.metadata.push(metadata.clone());
        }
    }

    pub(crate) fn carry_attachment(&mut self, attachment: &Attachment<'_>) {
        if let Some(parts) = &mut self.parts {
            parts.attachments.push(Attachment {
                log_time: attachment.log_time,
                create_time: attachment.create_time,
                name: attachment.name.clone(),
                media_type: attachment.media_type.clone(),
                data: attachment.data.to_vec().into(),
            });
        }
    }

    /// The part's `recorder` record: this part's count, its number, the session's counters so far, and
    /// where the session continues.
    pub(crate) fn part_record(&self, continued_in: Option<&Path>) -> BTreeMap<String, String> {
        let stats = self.shared.counters.snapshot();
        let mut values = BTreeMap::new();
        let part_messages = self
            .parts
            .as_ref()
            .map_or(stats.written, |parts| parts.part_messages);
        values.insert("messages_written".into(), part_messages.to_string());
        values.insert("session_messages_written".into(), stats.written.to_string());
        values.insert("dropped_queue_full".into(), stats.dropped_queue_full.to_string());
        values.insert("rejected".into(), stats.rejected.to_string());
        if let Some(parts) = &self.parts {
            values.insert("part".into(), parts.index.to_string());
            if let Some(session_id) = parts.session.metadata.get("session_id") {
                values.insert("session_id".into(), session_id.clone());
            }
        }
        if let Some(next) = continued_in.and_then(Path::file_name) {
            values.insert("continued_in".into(), next.to_string_lossy().into_owned());
        }
        values
    }

    fn rotate(&mut self, log_time: u64, channels: &mut Channels) -> Result<(), McapError> {
        let Some(next_index) = self.parts.as_ref().map(|parts| parts.index + 1) else {
            return Ok(());
        };
        let Some(session_path) = self.parts.as_ref().map(|parts| parts.session_path.clone()) else {
            return Ok(());
        };
        let next_path = part_path(&session_path, next_index);
        // Finish this part: its own record and summary.
        let record = Metadata {
            name: "recorder".into(),
            metadata: self.part_record(Some(&next_path)),
        };
        self.writer()?.write_metadata(&record)?;
        let Some(mut writer) = self.writer.take() else {
            return Err(McapError::AttemptedWriteAfterFailure);
        };
        writer.finish()?;
        writer.into_inner().flush()?;
        if let Some(file) = &self.sync_file {
            file.sync_data()?;
        }
        let Some(parts) = self.parts.as_mut() else {
            return Ok(());
        };
        if parts.index == 1 {
            let first = part_path(&session_path, 1);
            std::fs::rename(&session_path, &first)?;
            if let Some(last) = parts.on_disk.last_mut() {
                *last = first;
            }
        }
        let (sink, file) = (parts.open)(&next_path).map_err(to_mcap)?;
        let mut writer = Writer::with_options(sink, parts.write_options.clone())?;
        // Metadata and attachments first, then schemas and channels: written after them, a metadata
        // record would close a chunk holding no message and start the part's timeline at 0 (1970).
        writer.write_metadata(&parts.session)?;
        for metadata in &parts.metadata {
            writer.write_metadata(metadata)?;
        }
        for attachment in &parts.attachments {
            writer.attach(attachment)?;
        }
        parts.index = next_index;
        parts.on_disk.push(next_path.clone());
        parts.part_start = None;
        parts.part_bytes = 0;
        parts.part_messages = 0;
        self.writer = Some(writer);
        self.sync_file = Some(file);
        self.path = next_path.clone();
        self.shared.set_current_part(next_path);
        for key in &channels.order {
            let Some((topic, channel_id)) = channels.by_topic.get_mut(key) else {
                continue;
            };
            let schema = (topic.schema)();
            let writer = self
                .writer
                .as_mut()
                .ok_or(McapError::AttemptedWriteAfterFailure)?;
            let schema_id = writer.add_schema(&topic.schema_name, "jsonschema", &schema)?;
            *channel_id = writer.add_channel(schema_id, &topic.name, "json", &BTreeMap::new())?;
        }
        self.repeat_latched(log_time, channels)?;
        self.apply_retention(log_time, channels)
    }

    /// Write each latched topic's last message into the new part, at the part's start.
    fn repeat_latched(&mut self, log_time: u64, channels: &Channels) -> Result<(), McapError> {
        let (Some(parts), Some(writer)) = (self.parts.as_ref(), self.writer.as_mut()) else {
            return Ok(());
        };
        for (key, message) in &parts.latched {
            let Some((_, channel_id)) = channels.by_topic.get(key) else {
                continue;
            };
            let header = MessageHeader {
                channel_id: *channel_id,
                sequence: message.sequence,
                log_time,
                publish_time: log_time,
            };
            writer.write_to_known_channel(&header, &message.data)?;
        }
        Ok(())
    }

    /// Delete the oldest finished parts while the session keeps more than the retention allows, logging
    /// each deletion on `/events`.
    fn apply_retention(&mut self, log_time: u64, channels: &mut Channels) -> Result<(), McapError> {
        let mut notes = Vec::new();
        if let Some(parts) = self.parts.as_mut() {
            let sizes: Vec<u64> = parts
                .on_disk
                .iter()
                .map(|path| std::fs::metadata(path).map(|meta| meta.len()).unwrap_or(0))
                .collect();
            let mut total: u64 = sizes.iter().sum();
            let mut count = parts.on_disk.len();
            let mut next = 0;
            // The last part is the one being written: never deleted.
            while next + 1 < parts.on_disk.len() {
                let over_count = parts
                    .retention
                    .max_parts
                    .is_some_and(|limit| count > limit.max(1));
                let over_bytes = parts.retention.max_total_bytes.is_some_and(|limit| total > limit);
                if !over_count && !over_bytes {
                    break;
                }
                let path = parts.on_disk[next].clone();
                let note = match std::fs::remove_file(&path) {
                    Ok(()) => {
                        parts.deleted.push(path.clone());
                        format!(
                            "retention deleted {} ({} bytes), the oldest part of this session, to keep it within {}",
                            display_name(&path),
                            sizes[next],
                            describe(&parts.retention)
                        )
                    }
                    Err(error) => format!("retention could not delete {}: {error}", display_name(&path)),
                };
                notes.push(note);
                total -= sizes[next];
                count -= 1;
                next += 1;
            }
            parts.on_disk.drain(..next);
        }
        for note in notes {
            self.write_event(log_time, &note, channels)?;
        }
        Ok(())
    }

    fn write_event(&mut self, log_time: u64, text: &str, channels: &mut Channels) -> Result<(), McapError> {
        let Some(info) = self.parts.as_ref().map(|parts| Arc::clone(&parts.events.info)) else {
            return Ok(());
        };
        let Some(channel_id) = self.channel_for(&info, channels)? else {
            return Ok(());
        };
        let event = LogEvent::new(log_time, LogLevel::Warning, "recorder", text);
        let data = serde_json::to_vec(&event).map_err(|error| McapError::Io(std::io::Error::other(error)))?;
        let header = MessageHeader {
            channel_id,
            sequence: 0,
            log_time,
            publish_time: log_time,
        };
        self.writer()?.write_to_known_channel(&header, &data)?;
        if let Some(parts) = &mut self.parts {
            parts.part_messages += 1;
        }
        super::shared::Counters::add(&self.shared.counters.written);
        Ok(())
    }
}

fn describe(retention: &Retention) -> String {
    match (retention.max_parts, retention.max_total_bytes) {
        (Some(parts), Some(bytes)) => format!("{parts} parts and {bytes} bytes"),
        (Some(parts), None) => format!("{parts} parts"),
        (None, Some(bytes)) => format!("{bytes} bytes"),
        (None, None) => "no limit".into(),
    }
}

fn display_name(path: &Path) -> String {
    path.file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_else(|| path.display().to_string())
}

fn to_mcap(error: LogsError) -> McapError {
    McapError::Io(std::io::Error::other(error.to_string()))
}
