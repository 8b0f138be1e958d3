//! The recorder's settings, counters, alert and final report: plain values the runtime can show.

use std::fmt;
use std::path::PathBuf;
use std::time::Duration;

/// How the recorder queues, flushes and syncs.
#[derive(Debug, Clone, PartialEq)]
pub struct RecorderOptions {
    /// Messages the queue holds before `try_record` starts dropping.
    pub queue_capacity: usize,
    /// Close the open chunk at least this often, so a crash loses at most about this much.
    pub flush_interval: Duration,
    /// fsync at least this often (and on every key event and at the end).
    pub sync_interval: Duration,
    /// Close a chunk early once it holds this many uncompressed bytes.
    pub chunk_size: u64,
    /// zstd level. 1 by default: on this JSON it was both faster (377k against 250k messages per
    /// CPU-second) and smaller (115 against 120 bytes per message) than zstd's default level 3.
    pub compression_level: u32,
    /// zstd worker threads; 0 compresses on the recorder thread itself, which is faster here than
    /// handing small chunks to workers on a busy two-core machine.
    pub compression_threads: u32,
}

impl Default for RecorderOptions {
    fn default() -> Self {
        RecorderOptions {
            queue_capacity: 8_192,
            flush_interval: Duration::from_millis(500),
            sync_interval: Duration::from_secs(3),
            chunk_size: 4 * 1024 * 1024,
            compression_level: 1,
            compression_threads: 0,
        }
    }
}

/// When a message was received, when it was sampled, and the robot's sequence number.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MessageTime {
    /// Station receive time, Unix ns (MCAP `log_time`).
    pub log_time_unix_ns: u64,
    /// Sample time mapped onto the station clock, Unix ns (MCAP `publish_time`).
    pub publish_time_unix_ns: u64,
    /// The robot's sequence number, modulo 2³² (MCAP `sequence`); 0 if none.
    pub sequence: u32,
}

impl MessageTime {
    /// Received at `log_time_unix_ns`, no separate sample time, no sequence.
    pub fn at(log_time_unix_ns: u64) -> Self {
        MessageTime {
            log_time_unix_ns,
            publish_time_unix_ns: log_time_unix_ns,
            sequence: 0,
        }
    }

    /// A robot sample: received at `log`, sampled at `publish` (already mapped onto the station clock),
    /// with the robot's 64-bit sequence number (MCAP keeps its low 32 bits).
    pub fn sample(log_time_unix_ns: u64, publish_time_unix_ns: u64, robot_sequence: u64) -> Self {
        MessageTime {
            log_time_unix_ns,
            publish_time_unix_ns,
            sequence: u32::try_from(robot_sequence & u64::from(u32::MAX)).unwrap_or(0),
        }
    }
}

/// What happened to one `try_record` call.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Recorded {
    /// Queued for writing.
    Queued,
    /// The queue was full: dropped and counted.
    DroppedQueueFull,
    /// The message could not be serialized, or its log time was not an epoch time: counted.
    Rejected,
    /// The recorder has stopped (finished or failed): counted as dropped.
    Stopped,
}

/// Counters, readable at any time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RecorderStats {
    /// Messages accepted into the queue.
    pub queued: u64,
    /// Messages written to the file.
    pub written: u64,
    /// Messages dropped because the queue was full.
    pub dropped_queue_full: u64,
    /// Messages dropped because the recorder had stopped.
    pub dropped_stopped: u64,
    /// Messages refused: not serializable, a time before 2000 (a zero-based time), or a topic name reused
    /// with another type.
    pub rejected: u64,
    /// Chunks closed by the flush policy or key events.
    pub flushes: u64,
    /// fsyncs done.
    pub syncs: u64,
}

/// Something the operator must see: recording has stopped. Control goes on without it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecorderAlert {
    /// The file that was being written.
    pub path: PathBuf,
    /// What failed, with the operating system's words (e.g. "No space left on device").
    pub message: String,
    /// Messages written before the failure (they are readable after `station logs recover`).
    pub messages_written: u64,
}

impl fmt::Display for RecorderAlert {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            formatter,
            "RECORDING STOPPED: {} ({}); {} messages kept, control goes on",
            self.message,
            self.path.display(),
            self.messages_written
        )
    }
}

/// What a finished recording holds.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FinishReport {
    /// The file.
    pub path: PathBuf,
    /// Messages in the file.
    pub messages_written: u64,
    /// Counters at the end.
    pub stats: RecorderStats,
    /// File size in bytes.
    pub bytes: u64,
}
