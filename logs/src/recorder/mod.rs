//! The MCAP recorder thread behind a bounded queue, with the flush and fsync policy.
//!
//! Callers serialize on their own thread into a pooled buffer and hand it over with `try_send`, so
//! [`Recorder::try_record`] never blocks and does not allocate once warm; a full queue drops the message
//! and counts it. The thread closes a zstd chunk at least every [`RecorderOptions::flush_interval`] (so
//! `kill -9` loses at most about that much), fsyncs every [`RecorderOptions::sync_interval`] and on
//! [`Recorder::mark_key_event`], and writes the summary on [`Recorder::finish`] (also on drop, and from a
//! [`FinishHandle`] that a signal handler can hold).

mod rotate;
mod shared;
mod thread;
mod types;

use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::Ordering;
use std::sync::mpsc::{SyncSender, TrySendError, sync_channel};
use std::thread::JoinHandle;
use std::time::Duration;

use mcap::{Compression, WriteOptions, Writer};
use serde::Serialize;

pub use types::{
    FinishReport, MessageTime, Recorded, RecorderAlert, RecorderOptions, RecorderStats, Retention, Rotation,
};

use crate::clock::{EARLIEST_VALID_UNIX_NS, LogClock};
use crate::error::LogsError;
use crate::event::{LogEvent, LogLevel};
use crate::session::{LoadedFile, SessionInfo};
use crate::topic::Topic;
use shared::{Counters, Entry, Shared};
use thread::{FINISH_TIMEOUT, RecorderThread};

/// The conventional topic of human-readable events (`foxglove.Log`).
pub const EVENTS_TOPIC: &str = "/events";

/// Records one session to one MCAP file. Cheap to share by reference across threads (`&Recorder` is
/// `Sync`); finishing happens once, by [`Recorder::finish`], by drop, or through a [`FinishHandle`].
pub struct Recorder {
    sender: SyncSender<Entry>,
    shared: Arc<Shared>,
    clock: Arc<dyn LogClock>,
    events: Topic<LogEvent>,
    thread: Option<JoinHandle<()>>,
    path: PathBuf,
}

/// Finishes the recording from anywhere (e.g. the station's SIGINT/SIGTERM handler) and waits for it.
#[derive(Clone)]
pub struct FinishHandle {
    sender: SyncSender<Entry>,
    shared: Arc<Shared>,
    path: PathBuf,
}

impl FinishHandle {
    /// Ask the recorder thread to write what is queued and the summary, and wait up to `timeout` for it.
    pub fn finish_and_wait(&self, timeout: Duration) -> Result<FinishReport, LogsError> {
        request_finish(&self.sender, &self.shared);
        outcome_to_result(&self.path, self.shared.wait_result(timeout))
    }
}

impl Recorder {
    /// Create `path` (which must not exist), lock it against recovery by another process, write the
    /// header and the session metadata, and start the thread. A session longer than
    /// [`RecorderOptions::rotation`] continues in parts (`…-part0002.mcap`, [`crate::parts`]).
    pub fn create(
        path: &Path,
        session: &SessionInfo,
        options: RecorderOptions,
        clock: impl LogClock + 'static,
    ) -> Result<Recorder, LogsError> {
        let (sink, sync_file) = open_log_file(path)?;
        let opener: rotate::Opener<BufWriter<File>> = Box::new(|path: &Path| open_log_file(path));
        Self::start(
            sink,
            Some(sync_file),
            Some(opener),
            path,
            session,
            options,
            Arc::new(clock),
        )
    }

    /// Record into any seekable sink (tests: a sink that fails like a full disk). Without `opener` the
    /// session is never split.
    pub(crate) fn start<W: Write + Seek + Send + 'static>(
        sink: W,
        sync_file: Option<File>,
        opener: Option<rotate::Opener<W>>,
        path: &Path,
        session: &SessionInfo,
        options: RecorderOptions,
        clock: Arc<dyn LogClock>,
    ) -> Result<Recorder, LogsError> {
        let write_options = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .compression_level(options.compression_level)
            .compression_threads(options.compression_threads)
            .chunk_size(Some(options.chunk_size))
            .profile("")
            .library(format!("nao-station logs {}", env!("CARGO_PKG_VERSION")));
        let mut writer = Writer::with_options(sink, write_options.clone())
            .map_err(|source| LogsError::mcap("write header", path, source))?;
        let started = clock.now_unix_ns();
        let mut values = session.to_metadata(started);
        values.insert("session_id".into(), session_id(path, &values));
        let session_record = mcap::records::Metadata {
            name: "session".into(),
            metadata: values,
        };
        writer
            .write_metadata(&session_record)
            .map_err(|source| LogsError::mcap("write session metadata", path, source))?;
        let parts = opener.map(|open| rotate::Parts {
            open,
            write_options,
            rotation: options.rotation,
            retention: options.retention,
            session_path: path.to_path_buf(),
            session: session_record,
            metadata: Vec::new(),
            attachments: Vec::new(),
            index: 1,
            on_disk: vec![path.to_path_buf()],
            deleted: Vec::new(),
            part_start: None,
            part_bytes: 0,
            part_messages: 0,
            events: Topic::new(EVENTS_TOPIC),
            latched: BTreeMap::new(),
        });
        let capacity = options.queue_capacity.max(1);
        let (sender, receiver) = sync_channel(capacity);
        let shared = Arc::new(Shared::new(capacity + 64));
        let recorder_thread = RecorderThread {
            writer: Some(writer),
            sync_file,
            receiver,
            shared: Arc::clone(&shared),
            options,
            path: path.to_path_buf(),
            parts,
        };
        let thread = std::thread::Builder::new()
            .name("mcap-recorder".into())
            .spawn(move || recorder_thread.run())
            .map_err(|source| LogsError::Thread {
                path: path.to_path_buf(),
                source,
            })?;
        Ok(Recorder {
            sender,
            shared,
            clock,
            events: Topic::new(EVENTS_TOPIC),
            thread: Some(thread),
            path: path.to_path_buf(),
        })
    }

    /// The file the session was asked for (after a rotation its parts are found from it,
    /// [`crate::session_parts`]).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The file being written now: [`Recorder::path`] until the session first rotates, then its newest
    /// part.
    pub fn current_part(&self) -> PathBuf {
        self.shared.current_part().unwrap_or_else(|| self.path.clone())
    }

    /// The station time the recorder stamps messages with, Unix ns.
    pub fn now_unix_ns(&self) -> u64 {
        self.clock.now_unix_ns()
    }

    /// Record `message` received now (log time = publish time = the clock's now). Never blocks.
    pub fn try_record<T: Serialize>(&self, topic: &Topic<T>, message: &T) -> Recorded {
        self.try_record_at(topic, message, MessageTime::at(self.clock.now_unix_ns()))
    }

    /// Record `message` with explicit times and sequence. Never blocks.
    pub fn try_record_at<T: Serialize>(&self, topic: &Topic<T>, message: &T, time: MessageTime) -> Recorded {
        if self.shared.is_closing() {
            Counters::add(&self.shared.counters.dropped_stopped);
            return Recorded::Stopped;
        }
        let Some(entry) = self.prepare(topic, message, time) else {
            return Recorded::Rejected;
        };
        match self.sender.try_send(entry) {
            Ok(()) => {
                Counters::add(&self.shared.counters.queued);
                Recorded::Queued
            }
            Err(TrySendError::Full(entry)) => {
                self.recycle(entry);
                Counters::add(&self.shared.counters.dropped_queue_full);
                Recorded::DroppedQueueFull
            }
            Err(TrySendError::Disconnected(entry)) => {
                self.recycle(entry);
                Counters::add(&self.shared.counters.dropped_stopped);
                Recorded::Stopped
            }
        }
    }

    /// Record `message`, waiting for queue space: for lockstep and batch runs, where a dropped message
    /// would make the log differ from the run. Never use it on the live control path.
    pub fn record_waiting<T: Serialize>(&self, topic: &Topic<T>, message: &T, time: MessageTime) -> Recorded {
        if self.shared.is_closing() {
            Counters::add(&self.shared.counters.dropped_stopped);
            return Recorded::Stopped;
        }
        let Some(entry) = self.prepare(topic, message, time) else {
            return Recorded::Rejected;
        };
        match self.sender.send(entry) {
            Ok(()) => {
                Counters::add(&self.shared.counters.queued);
                Recorded::Queued
            }
            Err(error) => {
                self.recycle(error.0);
                Counters::add(&self.shared.counters.dropped_stopped);
                Recorded::Stopped
            }
        }
    }

    /// Record a human-readable event on `/events` (`foxglove.Log`), stamped now. Never blocks.
    pub fn try_log(&self, level: LogLevel, name: &str, message: &str) -> Recorded {
        let now = self.clock.now_unix_ns();
        let event = LogEvent::new(now, level, name, message);
        self.try_record_at(&self.events, &event, MessageTime::at(now))
    }

    /// Close the chunk and fsync as soon as the thread gets here: call on a fall, an emergency stop or
    /// anything the log must not lose. Never blocks.
    pub fn mark_key_event(&self) {
        if self.sender.try_send(Entry::KeyEvent).is_err() {
            // The queue is full: the flag makes the thread sync right after its current message.
            self.shared.sync_requested.store(true, Ordering::Relaxed);
        }
    }

    /// Keep a loaded file (parameters, model, policy) as an attachment, and its SHA-256 as `loaded_file`
    /// metadata. Fails rather than blocks if the queue is full.
    pub fn record_loaded_file(&self, file: &LoadedFile) -> Result<(), LogsError> {
        let now = self.clock.now_unix_ns();
        let mut values = BTreeMap::new();
        values.insert("kind".to_string(), file.kind.clone());
        values.insert("name".to_string(), file.name.clone());
        values.insert("media_type".to_string(), file.media_type.clone());
        values.insert("sha256".to_string(), file.sha256());
        values.insert("bytes".to_string(), file.bytes.len().to_string());
        values.insert("log_time_unix_ns".to_string(), now.to_string());
        self.send_once(
            Entry::Attachment {
                name: format!("{}/{}", file.kind, file.name),
                media_type: file.media_type.clone(),
                log_time: now,
                data: file.bytes.clone(),
            },
            &file.name,
        )?;
        self.write_metadata("loaded_file", values)
    }

    /// Write a metadata record. Fails rather than blocks if the queue is full.
    pub fn write_metadata(&self, name: &str, values: BTreeMap<String, String>) -> Result<(), LogsError> {
        self.send_once(
            Entry::Metadata {
                name: name.to_string(),
                values,
            },
            name,
        )
    }

    /// Counters so far.
    pub fn stats(&self) -> RecorderStats {
        self.shared.counters.snapshot()
    }

    /// Set once recording has stopped because of a write error: show it to the operator.
    pub fn alert(&self) -> Option<RecorderAlert> {
        self.shared.alert()
    }

    /// A handle that can finish the file from another thread (signal handler).
    pub fn finish_handle(&self) -> FinishHandle {
        FinishHandle {
            sender: self.sender.clone(),
            shared: Arc::clone(&self.shared),
            path: self.path.clone(),
        }
    }

    /// Write everything queued and the summary, fsync, and report. Check the result: a file whose finish
    /// failed has no summary and needs `station logs recover`.
    pub fn finish(mut self) -> Result<FinishReport, LogsError> {
        self.stop();
        outcome_to_result(&self.path, self.shared.result())
    }

    fn stop(&mut self) {
        if let Some(thread) = self.thread.take() {
            request_finish(&self.sender, &self.shared);
            if self.shared.wait_result(FINISH_TIMEOUT).is_some() {
                // The thread has set its result and returns right after; a panic there has nothing left
                // to lose, so its join error is not interesting.
                let _ = thread.join();
            }
        }
    }

    fn prepare<T: Serialize>(&self, topic: &Topic<T>, message: &T, time: MessageTime) -> Option<Entry> {
        if time.log_time_unix_ns < EARLIEST_VALID_UNIX_NS {
            Counters::add(&self.shared.counters.rejected);
            return None;
        }
        let mut data = self.shared.take_buffer();
        if crate::topic::encode(message, &mut data).is_err() {
            self.shared.return_buffer(data);
            Counters::add(&self.shared.counters.rejected);
            return None;
        }
        Some(Entry::Message {
            topic: Arc::clone(&topic.info),
            time,
            data,
        })
    }

    fn recycle(&self, entry: Entry) {
        if let Entry::Message { data, .. } = entry {
            self.shared.return_buffer(data);
        }
    }

    fn send_once(&self, entry: Entry, what: &str) -> Result<(), LogsError> {
        match self.sender.try_send(entry) {
            Ok(()) => Ok(()),
            Err(TrySendError::Full(_)) => Err(LogsError::QueueFull {
                what: what.to_string(),
            }),
            Err(TrySendError::Disconnected(_)) => Err(LogsError::Stopped {
                path: self.path.clone(),
                reason: self
                    .alert()
                    .map(|alert| alert.message)
                    .unwrap_or_else(|| "finished".into()),
            }),
        }
    }
}

impl Drop for Recorder {
    /// Finish the file if nobody did: an early return or a panic unwinding through the session still
    /// leaves a finished file.
    fn drop(&mut self) {
        self.stop();
    }
}

fn request_finish(sender: &SyncSender<Entry>, shared: &Shared) {
    shared.finish_requested.store(true, Ordering::Relaxed);
    // Wakes the thread if it is waiting; if the queue is full it is busy and sees the flag next message.
    let _ = sender.try_send(Entry::Finish);
}

fn outcome_to_result(
    path: &Path,
    outcome: Option<Result<FinishReport, RecorderAlert>>,
) -> Result<FinishReport, LogsError> {
    match outcome {
        Some(Ok(report)) => Ok(report),
        Some(Err(alert)) => Err(LogsError::Stopped {
            path: path.to_path_buf(),
            reason: alert.message,
        }),
        None => Err(LogsError::Stopped {
            path: path.to_path_buf(),
            reason: "the recorder thread did not finish in time".into(),
        }),
    }
}

/// Create a log file that must not exist yet, locked, behind a write buffer; plus a second handle to fsync.
fn open_log_file(path: &Path) -> Result<(BufWriter<File>, File), LogsError> {
    let file = OpenOptions::new()
        .write(true)
        .read(true)
        .create_new(true)
        .open(path)
        .map_err(|source| LogsError::io("create log file", path, source))?;
    lock_for_recording(&file, path)?;
    let sync_file = file
        .try_clone()
        .map_err(|source| LogsError::io("duplicate log file handle", path, source))?;
    Ok((BufWriter::with_capacity(256 * 1024, file), sync_file))
}

/// The session's id, the same in every part: a hash of the session metadata, its start time and the
/// file name, so two lockstep runs with one seed still write identical files.
fn session_id(path: &Path, values: &BTreeMap<String, String>) -> String {
    use sha2::{Digest, Sha256};
    let mut hash = Sha256::new();
    for (key, value) in values {
        hash.update(key.as_bytes());
        hash.update([0]);
        hash.update(value.as_bytes());
        hash.update([0]);
    }
    if let Some(name) = path.file_name() {
        hash.update(name.as_encoded_bytes());
    }
    hash.finalize()[..8]
        .iter()
        .map(|byte| format!("{byte:02x}"))
        .collect()
}

/// Take an exclusive advisory lock, held until the process ends (even by `kill -9`), so start-up recovery
/// in another station never rewrites a file that is still being recorded.
fn lock_for_recording(file: &File, path: &Path) -> Result<(), LogsError> {
    match file.try_lock() {
        Ok(()) => Ok(()),
        Err(std::fs::TryLockError::WouldBlock) => Err(LogsError::InUse {
            path: path.to_path_buf(),
        }),
        Err(std::fs::TryLockError::Error(source)) => Err(LogsError::io("lock log file", path, source)),
    }
}

/// Whether another open handle holds the recording lock on `path` (it is being recorded right now).
pub fn is_being_recorded(path: &Path) -> bool {
    let Ok(file) = File::open(path) else {
        return false;
    };
    match file.try_lock_shared() {
        Ok(()) => {
            let _ = file.unlock();
            false
        }
        Err(std::fs::TryLockError::WouldBlock) => true,
        Err(std::fs::TryLockError::Error(_)) => false,
    }
}

#[cfg(test)]
mod tests;

#[cfg(test)]
mod rotation_tests;
