//! The recorder thread: takes entries off the queue, writes them as MCAP, closes a chunk at least every
//! flush interval, fsyncs every sync interval and on key events, and finishes the file at the end.
//!
//! A write error stops the thread cleanly: it raises an alert, tries once to finish the file, and exits;
//! callers then see `Recorded::Stopped`. It never panics on I/O.

use std::collections::{BTreeMap, HashMap};
use std::fs::File;
use std::io::{Seek, Write};
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use mcap::records::MessageHeader;
use mcap::{Attachment, McapError, Writer};

use super::rotate::Parts;
use super::shared::{Counters, Entry, Shared};
use super::types::{FinishReport, RecorderAlert, RecorderOptions};
use crate::topic::TopicInfo;

/// Everything the thread owns.
pub(crate) struct RecorderThread<W: Write + Seek> {
    /// `None` once finished: the MCAP writer panics if written after `finish`, so it is taken out.
    pub(crate) writer: Option<Writer<W>>,
    /// A second handle on the file for fsync (the MCAP writer does not lend its sink out); `None` for
    /// sinks that are not files.
    pub(crate) sync_file: Option<File>,
    pub(crate) receiver: Receiver<Entry>,
    pub(crate) shared: Arc<Shared>,
    pub(crate) options: RecorderOptions,
    /// The part being written.
    pub(crate) path: PathBuf,
    /// Rotation and retention; `None` for sinks that are not files (tests).
    pub(crate) parts: Option<Parts<W>>,
}

pub(crate) struct Channels {
    /// Keyed by the address of the topic's shared info, which the map keeps alive so it cannot be reused.
    pub(crate) by_topic: HashMap<usize, (Arc<TopicInfo>, u16)>,
    /// Topic name → schema name, to refuse one name used with two types.
    pub(crate) by_name: HashMap<String, String>,
    /// Keys of `by_topic` in the order their channels were first written, so every part numbers its
    /// schemas and channels alike.
    pub(crate) order: Vec<usize>,
}

enum Step {
    Continue,
    Finish,
}

impl<W: Write + Seek> RecorderThread<W> {
    pub(crate) fn run(mut self) {
        let mut channels = Channels {
            by_topic: HashMap::new(),
            by_name: HashMap::new(),
            order: Vec::new(),
        };
        let mut next_flush = Instant::now() + self.options.flush_interval;
        let mut next_sync = Instant::now() + self.options.sync_interval;
        let mut unflushed = false;
        let mut unsynced = false;
        let outcome = loop {
            if self.shared.finish_requested.load(Ordering::Relaxed) {
                break self.drain_and_finish(&mut channels);
            }
            let wait = next_flush.saturating_duration_since(Instant::now());
            let step = match self.receiver.recv_timeout(wait) {
                Ok(entry) => {
                    unflushed = true;
                    unsynced = true;
                    self.handle(entry, &mut channels)
                }
                Err(RecvTimeoutError::Timeout) => Ok(Step::Continue),
                Err(RecvTimeoutError::Disconnected) => Ok(Step::Finish),
            };
            match step {
                Ok(Step::Continue) => {}
                Ok(Step::Finish) => break self.drain_and_finish(&mut channels),
                Err(error) => break Err(self.fail("write", &error)),
            }
            let now = Instant::now();
            let sync_now =
                self.shared.sync_requested.swap(false, Ordering::Relaxed) || (unsynced && now >= next_sync);
            if sync_now {
                if let Err(error) = self.flush_and_sync() {
                    break Err(error);
                }
                unflushed = false;
                unsynced = false;
                next_sync = now + self.options.sync_interval;
                next_flush = now + self.options.flush_interval;
            } else if now >= next_flush {
                if unflushed {
                    if let Err(error) = self.flush() {
                        break Err(error);
                    }
                    unflushed = false;
                }
                next_flush = now + self.options.flush_interval;
            }
        };
        if let Err(alert) = &outcome {
            self.shared.raise_alert(alert.clone());
        }
        self.shared.set_result(outcome);
    }

    fn handle(&mut self, entry: Entry, channels: &mut Channels) -> Result<Step, McapError> {
        match entry {
            Entry::Message { topic, time, data } => {
                if let Err(error) = self.rotate_if_due(time.log_time_unix_ns, channels) {
                    self.shared.return_buffer(data);
                    return Err(error);
                }
                let written = match self.channel_for(&topic, channels)? {
                    Some(channel_id) => {
                        let header = MessageHeader {
                            channel_id,
                            sequence: time.sequence,
                            log_time: time.log_time_unix_ns,
                            publish_time: time.publish_time_unix_ns,
                        };
                        self.writer()?.write_to_known_channel(&header, &data)?;
                        if topic.latched {
                            self.keep_latched(Arc::as_ptr(&topic) as usize, time.sequence, &data);
                        }
                        true
                    }
                    None => false,
                };
                self.shared.return_buffer(data);
                Counters::add(if written {
                    &self.shared.counters.written
                } else {
                    &self.shared.counters.rejected
                });
            }
            Entry::Metadata { name, values } => {
                let metadata = mcap::records::Metadata {
                    name,
                    metadata: values,
                };
                self.writer()?.write_metadata(&metadata)?;
                self.carry_metadata(&metadata);
            }
            Entry::Attachment {
                name,
                media_type,
                log_time,
                data,
            } => {
                let attachment = Attachment {
                    log_time,
                    create_time: log_time,
                    name,
                    media_type,
                    data: data.into(),
                };
                self.writer()?.attach(&attachment)?;
                self.carry_attachment(&attachment);
            }
            Entry::KeyEvent => self.shared.sync_requested.store(true, Ordering::Relaxed),
            Entry::Finish => return Ok(Step::Finish),
        }
        Ok(Step::Continue)
    }

    /// The channel of a topic, registering channel and schema on first use; `None` if the name is already
    /// taken by a topic of another type.
    pub(crate) fn channel_for(
        &mut self,
        topic: &Arc<TopicInfo>,
        channels: &mut Channels,
    ) -> Result<Option<u16>, McapError> {
        let key = Arc::as_ptr(topic) as usize;
        if let Some((_, channel_id)) = channels.by_topic.get(&key) {
            return Ok(Some(*channel_id));
        }
        if let Some(schema_name) = channels.by_name.get(topic.name.as_ref())
            && *schema_name != topic.schema_name
        {
            return Ok(None);
        }
        let schema = (topic.schema)();
        // The writer returns the existing ids when the same schema and channel are added again, so two
        // `Topic` values of the same name and type share one channel.
        let schema_id = self
            .writer()?
            .add_schema(&topic.schema_name, "jsonschema", &schema)?;
        let channel_id = self
            .writer()?
            .add_channel(schema_id, &topic.name, "json", &BTreeMap::new())?;
        channels
            .by_name
            .insert(topic.name.to_string(), topic.schema_name.to_string());
        channels.by_topic.insert(key, (Arc::clone(topic), channel_id));
        channels.order.push(key);
        Ok(Some(channel_id))
    }

    pub(crate) fn writer(&mut self) -> Result<&mut Writer<W>, McapError> {
        self.writer.as_mut().ok_or(McapError::AttemptedWriteAfterFailure)
    }

    fn flush(&mut self) -> Result<(), RecorderAlert> {
        let flushed = self.writer().and_then(|writer| writer.flush());
        flushed.map_err(|error| self.fail("flush", &error))?;
        self.note_part_size();
        Counters::add(&self.shared.counters.flushes);
        Ok(())
    }

    fn flush_and_sync(&mut self) -> Result<(), RecorderAlert> {
        self.flush()?;
        self.sync()
    }

    fn sync(&mut self) -> Result<(), RecorderAlert> {
        if let Some(file) = &self.sync_file {
            file.sync_data()
                .map_err(|error| self.fail("fsync", &McapError::Io(error)))?;
        }
        Counters::add(&self.shared.counters.syncs);
        Ok(())
    }

    fn drain_and_finish(&mut self, channels: &mut Channels) -> Result<FinishReport, RecorderAlert> {
        // What is already queued was accepted, so it is written before the summary.
        while let Ok(entry) = self.receiver.try_recv() {
            if let Err(error) = self.handle(entry, channels) {
                return Err(self.fail("write", &error));
            }
        }
        let stats = self.shared.counters.snapshot();
        let metadata = mcap::records::Metadata {
            name: "recorder".into(),
            metadata: self.part_record(None),
        };
        let written = self.writer().and_then(|writer| writer.write_metadata(&metadata));
        written.map_err(|error| self.fail("write", &error))?;
        let Some(mut writer) = self.writer.take() else {
            return Err(self.fail("finish", &McapError::AttemptedWriteAfterFailure));
        };
        if let Err(error) = writer.finish() {
            return Err(self.fail("finish (write summary)", &error));
        }
        let mut sink = writer.into_inner();
        sink.flush()
            .map_err(|error| self.fail("finish (flush)", &McapError::Io(error)))?;
        drop(sink);
        self.sync()?;
        let (parts, deleted_parts) = match &self.parts {
            Some(parts) => (parts.on_disk.clone(), parts.deleted.clone()),
            None => (vec![self.path.clone()], Vec::new()),
        };
        let bytes = parts
            .iter()
            .filter_map(|path| std::fs::metadata(path).ok())
            .map(|metadata| metadata.len())
            .sum();
        Ok(FinishReport {
            path: parts.first().cloned().unwrap_or_else(|| self.path.clone()),
            parts,
            deleted_parts,
            messages_written: stats.written,
            stats: self.shared.counters.snapshot(),
            bytes,
        })
    }

    fn fail(&self, operation: &str, error: &McapError) -> RecorderAlert {
        let message = match error {
            McapError::Io(io) => format!("{operation} failed: {io}"),
            other => format!("{operation} failed: {other}"),
        };
        RecorderAlert {
            path: self.path.clone(),
            message,
            messages_written: self.shared.counters.written.load(Ordering::Relaxed),
        }
    }
}

/// How long `Recorder::drop` waits for the thread to finish the file.
pub(crate) const FINISH_TIMEOUT: Duration = Duration::from_secs(10);
