//! Review and replay access to a finished log: seek by time, read a window, iterate one topic, or stream
//! every message in log-time order for replay. Only the chunks that overlap the asked-for time are read.

use std::cmp::Reverse;
use std::collections::{BTreeSet, BinaryHeap, HashMap};
use std::path::Path;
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

/// An open finished log, ready for seeking.
pub struct LogIndex {
    file: LogFile,
    /// channel id → (topic, schema)
    channels: HashMap<u16, (Arc<str>, Arc<str>)>,
    /// Chunk indexes sorted by start time.
    chunks: Vec<mcap::records::ChunkIndex>,
}

impl LogIndex {
    /// Open a finished log ([`LogsError::Unfinished`] for one that needs recovery first).
    pub fn open(path: &Path) -> Result<LogIndex, LogsError> {
        let file = LogFile::open(path)?;
        let channels = file
            .summary
            .channels
            .iter()
            .map(|(id, channel)| {
                let schema = channel
                    .schema
                    .as_ref()
                    .map(|schema| schema.name.as_str())
                    .unwrap_or("");
                (*id, (Arc::from(channel.topic.as_str()), Arc::from(schema)))
            })
            .collect();
        let mut chunks = file.summary.chunk_indexes.clone();
        chunks.sort_by_key(|chunk| (chunk.message_start_time, chunk.chunk_start_offset));
        Ok(LogIndex {
            file,
            channels,
            chunks,
        })
    }

    /// First log time, Unix ns.
    pub fn start_unix_ns(&self) -> u64 {
        self.file
            .summary
            .stats
            .as_ref()
            .map(|stats| stats.message_start_time)
            .unwrap_or(0)
    }

    /// Last log time, Unix ns.
    pub fn end_unix_ns(&self) -> u64 {
        self.file
            .summary
            .stats
            .as_ref()
            .map(|stats| stats.message_end_time)
            .unwrap_or(0)
    }

    /// Messages in the file.
    pub fn message_count(&self) -> u64 {
        self.file
            .summary
            .stats
            .as_ref()
            .map(|stats| stats.message_count)
            .unwrap_or(0)
    }

    /// Topics, by name.
    pub fn topics(&self) -> Vec<IndexedTopic> {
        let counts = self
            .file
            .summary
            .stats
            .as_ref()
            .map(|stats| stats.channel_message_counts.clone())
            .unwrap_or_default();
        let mut topics: Vec<IndexedTopic> = self
            .channels
            .iter()
            .map(|(id, (topic, schema))| IndexedTopic {
                topic: topic.to_string(),
                schema: schema.to_string(),
                messages: counts.get(id).copied().unwrap_or(0),
            })
            .collect();
        topics.sort_by(|left, right| left.topic.cmp(&right.topic));
        topics
    }

    /// Every message with `start ≤ log time < end` (Unix ns), in log-time order (file order on ties).
    pub fn messages_between(&mut self, start: u64, end: u64) -> Result<Vec<RecordedMessage>, LogsError> {
        self.window(start, end, None)
    }

    /// Messages of one topic with `start ≤ log time < end`, in log-time order.
    pub fn topic_between(
        &mut self,
        topic: &str,
        start: u64,
        end: u64,
    ) -> Result<Vec<RecordedMessage>, LogsError> {
        let ids: BTreeSet<u16> = self
            .channels
            .iter()
            .filter(|(_, (name, _))| name.as_ref() == topic)
            .map(|(id, _)| *id)
            .collect();
        if ids.is_empty() {
            return Err(LogsError::UnknownTopic {
                path: self.file.path.clone(),
                topic: topic.to_string(),
            });
        }
        self.window(start, end, Some(&ids))
    }

    /// The latest message of `topic` at or before `time` (what a review cursor shows).
    pub fn latest_at(&mut self, topic: &str, time: u64) -> Result<Option<RecordedMessage>, LogsError> {
        let ids: BTreeSet<u16> = self
            .channels
            .iter()
            .filter(|(_, (name, _))| name.as_ref() == topic)
            .map(|(id, _)| *id)
            .collect();
        let mut candidates: Vec<mcap::records::ChunkIndex> = self
            .chunks
            .iter()
            .filter(|chunk| chunk.message_start_time <= time)
            .filter(|chunk| ids.iter().any(|id| chunk.message_index_offsets.contains_key(id)))
            .cloned()
            .collect();
        // Latest chunks first; stop once no older chunk can beat what was found.
        candidates.sort_by_key(|chunk| Reverse(chunk.message_end_time));
        let mut best: Option<RawRecord> = None;
        for chunk in &candidates {
            if best
                .as_ref()
                .is_some_and(|found| found.header.log_time > chunk.message_end_time)
            {
                break;
            }
            for record in self.file.chunk_messages(chunk)? {
                let fits = ids.contains(&record.header.channel_id) && record.header.log_time <= time;
                let later = best
                    .as_ref()
                    .is_none_or(|found| record.header.log_time >= found.header.log_time);
                if fits && later {
                    best = Some(record);
                }
            }
        }
        Ok(best.and_then(|record| self.to_message(record)))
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
        only: Option<&BTreeSet<u16>>,
    ) -> Result<Vec<RecordedMessage>, LogsError> {
        let overlapping: Vec<mcap::records::ChunkIndex> = self
            .chunks
            .iter()
            .filter(|chunk| chunk.message_start_time < end && chunk.message_end_time >= start)
            .filter(|chunk| {
                only.is_none_or(|ids| ids.iter().any(|id| chunk.message_index_offsets.contains_key(id)))
            })
            .cloned()
            .collect();
        let mut found = Vec::new();
        for chunk in &overlapping {
            for record in self.file.chunk_messages(chunk)? {
                let time = record.header.log_time;
                if time < start || time >= end {
                    continue;
                }
                if only.is_some_and(|ids| !ids.contains(&record.header.channel_id)) {
                    continue;
                }
                if let Some(message) = self.to_message(record) {
                    found.push(message);
                }
            }
        }
        // Stable: equal times keep file order.
        found.sort_by_key(|message| message.log_time_unix_ns);
        Ok(found)
    }

    fn to_message(&self, record: RawRecord) -> Option<RecordedMessage> {
        let (topic, schema) = self.channels.get(&record.header.channel_id)?;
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
                .map(|chunk| chunk.message_start_time);
            if let Some(Reverse((time, _, _))) = self.pending.peek()
                && next_chunk_start.is_none_or(|start| *time < start)
            {
                return self.pending.pop().map(|Reverse((_, _, message))| Ok(message.0));
            }
            let chunk = self.index.chunks.get(self.next_chunk)?.clone();
            self.next_chunk += 1;
            let records = match self.index.file.chunk_messages(&chunk) {
                Ok(records) => records,
                Err(error) => return Some(Err(error)),
            };
            for record in records {
                if let Some(message) = self.index.to_message(record) {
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
