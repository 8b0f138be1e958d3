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
    /// When to close the file and continue the session in a new part (`…-part0002.mcap`).
    pub rotation: Rotation,
    /// How many parts of this session to keep on disk.
    pub retention: Retention,
}

/// When a long session continues in a new file. Either limit ends a part; `None` disables it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rotation {
    /// Start a new part once the file holds this many bytes (checked at every closed chunk and every 256
    /// messages, so a part ends within one chunk, at most 4 MiB of JSON, of the limit).
    pub max_bytes: Option<u64>,
    /// Start a new part once a message's log time is this far past the part's first message.
    pub max_duration: Option<Duration>,
}

impl Rotation {
    /// 512 MiB or 30 minutes, whichever comes first: about four hours of walking at 117 MB an hour would
    /// otherwise be one file, and Foxglove loads a part of this size in a few seconds.
    pub const DEFAULT: Rotation = Rotation {
        max_bytes: Some(512 * 1024 * 1024),
        max_duration: Some(Duration::from_secs(30 * 60)),
    };

    /// Never split: one file per session.
    pub const NEVER: Rotation = Rotation {
        max_bytes: None,
        max_duration: None,
    };
}

impl Default for Rotation {
    fn default() -> Self {
        Rotation::DEFAULT
    }
}

/// Which finished parts of the session stay on disk. The oldest go first; the part being written is never
/// deleted, and every deletion is logged as an event on `/events`. `None`: no limit (the default).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Retention {
    /// Keep at most this many bytes of the session's parts, the one being written included.
    pub max_total_bytes: Option<u64>,
    /// Keep at most this many parts, the one being written included.
    pub max_parts: Option<usize>,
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
            rotation: Rotation::DEFAULT,
            retention: Retention::default(),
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
    /// The file: the requested path, or its first part still on disk if the session was split.
    pub path: PathBuf,
    /// Every part of the session still on disk, in order (one, `path`, unless the session was split).
    pub parts: Vec<PathBuf>,
    /// Parts deleted by the retention limit.
    pub deleted_parts: Vec<PathBuf>,
    /// Messages in the session (all parts, deleted ones included).
    pub messages_written: u64,
    /// Counters at the end.
    pub stats: RecorderStats,
    /// Bytes of the parts still on disk.
    pub bytes: u64,
}
