//! Review and replay access to a finished log: seek by time, read a window, iterate one topic, or stream
//! every message in log-time order for replay. Only the chunks that overlap the asked-for time are read.

use std::cmp::Reverse;
use std::collections::{BTreeSet, BinaryHeap, HashMap};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::de::DeserializeOwned;

use super::file::{LogFile, RawRecord};
use crate::error::LogsError;

/// One recorded message with its topic.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecordedMessage {
    /// Topic name.
    pub topic: Arc<str>,
    /// Schema name (e.g. `SensorFrame`, `foxglove.Log`).
    pub schema: Arc<str>,
    /// MCAP sequence (the robot's, modulo 2³²).
    pub sequence: u32,
    /// Station receive time, Unix ns.
    pub log_time_unix_ns: u64,
    /// Sample time on the station clock, Unix ns.
    pub publish_time_unix_ns: u64,
    /// The JSON bytes.
    pub data: Vec<u8>,
}

impl RecordedMessage {
    /// Decode the JSON into `T`.
    pub fn decode<T: DeserializeOwned>(&self) -> Result<T, LogsError> {
        serde_json::from_slice(&self.data).map_err(|source| LogsError::Serialize {
            topic: self.topic.to_string(),
            source,
        })
    }
}

/// A topic as listed by [`LogIndex::topics`].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct IndexedTopic {
    /// Topic name.
    pub topic: String,
    /// Schema name.
    pub schema: String,
    /// Messages.
    pub messages: u64,
}

/// A chunk of one of the session's files.
#[derive(Debug, Clone)]
struct IndexedChunk {
    /// Which of [`LogIndex`]'s files.
    file: usize,
    index: mcap::records::ChunkIndex,
}

/// A channel of one of the session's files: `(file, channel id)`. Parts number their channels alike, but
/// other writers need not.
type ChannelKey = (usize, u16);

/// An open finished log, ready for seeking: one file, or every part of a split session as one
/// ([`crate::session_parts`]).
pub struct LogIndex {
    files: Vec<LogFile>,
    channels: HashMap<ChannelKey, (Arc<str>, Arc<str>)>,
    /// Chunk indexes of every file, sorted by start time.
    chunks: Vec<IndexedChunk>,
}

impl LogIndex {
    /// Open a finished log ([`LogsError::Unfinished`] for one that needs recovery first). `path` may be a
    /// split session: a directory of its parts, one of its parts, or the name it was recorded under.
    pub fn open(path: &Path) -> Result<LogIndex, LogsError> {
        LogIndex::open_parts(path, &crate::parts::session_parts(path)?)
    }

    /// Open one file only, even if it is a part of a split session.
    pub fn open_file(path: &Path) -> Result<LogIndex, LogsError> {
        LogIndex::open_parts(path, &[path.to_path_buf()])
    }

    fn open_parts(path: &Path, parts: &[PathBuf]) -> Result<LogIndex, LogsError> {
        let mut files = Vec::with_capacity(parts.len());
        for part in parts {
            files.push(LogFile::open(part)?);
        }
        if files.len() > 1 {
            check_one_session(path, &mut files)?;
        }
        let mut channels = HashMap::new();
        let mut chunks = Vec::new();
        for (number, file) in files.iter().enumerate() {
            for (id, channel) in &file.summary.channels {
                let schema = channel
                    .schema
                    .as_ref()
                    .map(|schema| schema.name.as_str())
                    .unwrap_or("");
                channels.insert(
                    (number, *id),
                    (Arc::from(channel.topic.as_str()), Arc::from(schema)),
                );
            }
            chunks.extend(file.summary.chunk_indexes.iter().map(|index| IndexedChunk {
                file: number,
                index: index.clone(),
            }));
        }
        chunks.sort_by_key(|chunk| {
            (
                chunk.index.message_start_time,
                chunk.file,
                chunk.index.chunk_start_offset,
            )
        });
        Ok(LogIndex {
            files,
            channels,
            chunks,
        })
    }

    /// The files read, in order (one unless the session was split).
    pub fn files(&self) -> Vec<&Path> {
        self.files.iter().map(|file| file.path.as_path()).collect()
    }

    fn stats(&self) -> impl Iterator<Item = &mcap::records::Statistics> {
        self.files.iter().filter_map(|file| file.summary.stats.as_ref())
    }

    /// First log time, Unix ns.
    pub fn start_unix_ns(&self) -> u64 {
        self.stats()
            .filter(|stats| stats.message_count > 0)
            .map(|stats| stats.message_start_time)
            .min()
            .unwrap_or(0)
    }

    /// Last log time, Unix ns.
    pub fn end_unix_ns(&self) -> u64 {
        self.stats()
            .map(|stats| stats.message_end_time)
            .max()
            .unwrap_or(0)
    }

    /// Messages in the log (all parts).
    pub fn message_count(&self) -> u64 {
        self.stats().map(|stats| stats.message_count).sum()
    }

    /// Topics, by name, with their counts over all parts.
    pub fn topics(&self) -> Vec<IndexedTopic> {
        let mut topics: Vec<IndexedTopic> = Vec::new();
        for ((file, id), (topic, schema)) in &self.channels {
            let messages = self.files[*file]
                .summary
                .stats
                .as_ref()
                .and_then(|stats| stats.channel_message_counts.get(id).copied())
                .unwrap_or(0);
            match topics
                .iter_mut()
                .find(|known| known.topic == topic.as_ref() && known.schema == schema.as_ref())
            {
                Some(known) => known.messages += messages,
                None => topics.push(IndexedTopic {
                    topic: topic.to_string(),
                    schema: schema.to_string(),
                    messages,
                }),
            }
        }
        topics.sort_by(|left, right| left.topic.cmp(&right.topic));
        topics
    }

    /// Every message with `start ≤ log time < end` (Unix ns), in log-time order (file order on ties).
    pub fn messages_between(&mut self, start: u64, end: u64) -> Result<Vec<RecordedMessage>, LogsError> {
        self.window(start, end, None)
    }

    fn topic_keys(&self, topic: &str) -> BTreeSet<ChannelKey> {
        self.channels
            .iter()
            .filter(|(_, (name, _))| name.as_ref() == topic)
            .map(|(key, _)| *key)
            .collect()
    }

    /// Messages of one topic with `start ≤ log time < end`, in log-time order.
    pub fn topic_between(
        &mut self,
        topic: &str,
        start: u64,
        end: u64,
    ) -> Result<Vec<RecordedMessage>, LogsError> {
        let keys = self.topic_keys(topic);
        if keys.is_empty() {
            return Err(LogsError::UnknownTopic {
                path: self
                    .files
                    .first()
                    .map(|file| file.path.clone())
                    .unwrap_or_default(),
                topic: topic.to_string(),
            });
        }
        self.window(start, end, Some(&keys))
    }

    /// The latest message of `topic` at or before `time` (what a review cursor shows).
    pub fn latest_at(&mut self, topic: &str, time: u64) -> Result<Option<RecordedMessage>, LogsError> {
        let keys = self.topic_keys(topic);
        let mut candidates: Vec<IndexedChunk> = self
            .chunks
            .iter()
            .filter(|chunk| chunk.index.message_start_time <= time)
            .filter(|chunk| holds_any(chunk, &keys))
            .cloned()
            .collect();
        // Latest chunks first; stop once no older chunk can beat what was found.
        candidates.sort_by_key(|chunk| Reverse(chunk.index.message_end_time));
        let mut best: Option<(usize, RawRecord)> = None;
        for chunk in &candidates {
            if best
                .as_ref()
                .is_some_and(|(_, found)| found.header.log_time > chunk.index.message_end_time)
            {
                break;
            }
            for record in self.files[chunk.file].chunk_messages(&chunk.index)? {
                let fits =
                    keys.contains(&(chunk.file, record.header.channel_id)) && record.header.log_time <= time;
                let later = best
                    .as_ref()
                    .is_none_or(|(_, found)| record.header.log_time >= found.header.log_time);
                if fits && later {
                    best = Some((chunk.file, record));
                }
            }
        }
        Ok(best.and_then(|(file, record)| self.to_message(file, record)))
    }

    /// Every message in log-time order, chunk by chunk (for replay); memory stays at a few chunks.
    pub fn replay(&mut self) -> ReplayMessages<'_> {
        ReplayMessages {
            index: self,
            next_chunk: 0,
            pending: BinaryHeap::new(),
            order: 0,
        }
    }

    fn window(
        &mut self,
        start: u64,
        end: u64,
        only: Option<&BTreeSet<ChannelKey>>,
    ) -> Result<Vec<RecordedMessage>, LogsError> {
        let overlapping: Vec<IndexedChunk> = self
            .chunks
            .iter()
            .filter(|chunk| chunk.index.message_start_time < end && chunk.index.message_end_time >= start)
            .filter(|chunk| only.is_none_or(|keys| holds_any(chunk, keys)))
            .cloned()
            .collect();
        let mut found = Vec::new();
        for chunk in &overlapping {
            for record in self.files[chunk.file].chunk_messages(&chunk.index)? {
                let time = record.header.log_time;
                if time < start || time >= end {
                    continue;
                }
                if only.is_some_and(|keys| !keys.contains(&(chunk.file, record.header.channel_id))) {
                    continue;
                }
                if let Some(message) = self.to_message(chunk.file, record) {
                    found.push(message);
                }
            }
        }
        // Stable: equal times keep file order.
        found.sort_by_key(|message| message.log_time_unix_ns);
        Ok(found)
    }

    fn to_message(&self, file: usize, record: RawRecord) -> Option<RecordedMessage> {
        let (topic, schema) = self.channels.get(&(file, record.header.channel_id))?;
        Some(RecordedMessage {
            topic: Arc::clone(topic),
            schema: Arc::clone(schema),
            sequence: record.header.sequence,
            log_time_unix_ns: record.header.log_time,
            publish_time_unix_ns: record.header.publish_time,
            data: record.data,
        })
    }
}

/// Whether `chunk` holds a message of any of `keys`' channels (from its message index offsets).
fn holds_any(chunk: &IndexedChunk, keys: &BTreeSet<ChannelKey>) -> bool {
    chunk
        .index
        .message_index_offsets
        .keys()
        .any(|id| keys.contains(&(chunk.file, *id)))
}

/// Refuse parts whose `session` records name different sessions (a directory of two sessions' parts).
fn check_one_session(path: &Path, files: &mut [LogFile]) -> Result<(), LogsError> {
    let mut first: Option<(String, PathBuf)> = None;
    for file in files.iter_mut() {
        let id = file
            .metadata()
            .into_iter()
            .find(|record| record.name == "session")
            .and_then(|record| record.metadata.get("session_id").cloned());
        let Some(id) = id else {
            continue;
        };
        match &first {
            None => first = Some((id, file.path.clone())),
            Some((known, known_path)) if *known != id => {
                return Err(LogsError::NotOneSession {
                    path: path.to_path_buf(),
                    reason: format!(
                        "{} belongs to session {id}, {} to session {known}",
                        file.path.display(),
                        known_path.display()
                    ),
                });
            }
            Some(_) => {}
        }
    }
    Ok(())
}

/// Iterator over every message in log-time order; see [`LogIndex::replay`].
pub struct ReplayMessages<'a> {
    index: &'a mut LogIndex,
    next_chunk: usize,
    /// (time, order read) → message; a min-heap through `Reverse`.
    pending: BinaryHeap<Reverse<(u64, u64, PendingMessage)>>,
    order: u64,
}

/// Wrapper so the heap orders by time and read order only.
#[derive(Debug)]
struct PendingMessage(RecordedMessage);

impl PartialEq for PendingMessage {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}
impl Eq for PendingMessage {}
impl PartialOrd for PendingMessage {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for PendingMessage {
    fn cmp(&self, _: &Self) -> std::cmp::Ordering {
        std::cmp::Ordering::Equal
    }
}

impl Iterator for ReplayMessages<'_> {
    type Item = Result<RecordedMessage, LogsError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            // A pending message is safe to yield once no unread chunk can hold an earlier one.
            let next_chunk_start = self
                .index
                .chunks
                .get(self.next_chunk)
                .map(|chunk| chunk.index.message_start_time);
            if let Some(Reverse((time, _, _))) = self.pending.peek()
                && next_chunk_start.is_none_or(|start| *time < start)
            {
                return self.pending.pop().map(|Reverse((_, _, message))| Ok(message.0));
            }
            let chunk = self.index.chunks.get(self.next_chunk)?.clone();
            self.next_chunk += 1;
            let records = match self.index.files[chunk.file].chunk_messages(&chunk.index) {
                Ok(records) => records,
                Err(error) => return Some(Err(error)),
            };
            for record in records {
                if let Some(message) = self.index.to_message(chunk.file, record) {
                    self.order += 1;
                    self.pending.push(Reverse((
                        message.log_time_unix_ns,
                        self.order,
                        PendingMessage(message),
                    )));
                }
            }
        }
    }
}
