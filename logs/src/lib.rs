//! MCAP recording, review, export and the replay source for the NAO control station.
//!
//! A recorder that runs on its own thread behind a bounded queue and never blocks control, with a flush
//! policy that bounds what a crash can lose; readers, statistics, recovery of unfinished files and export.
//! It is *not* a decision maker: replay feeds recorded inputs back into `control`, which recomputes.
//!
//! Every message is `json` with a `jsonschema` schema generated from its Rust type, so Foxglove shows every
//! topic without plugins; human-readable events use the well-known `foxglove.Log` schema.
//!
//! ```no_run
//! use logs::{MonotonicClock, Recorder, RecorderOptions, SessionInfo, Topic};
//! use protocol::SensorFrame;
//!
//! # fn main() -> Result<(), logs::LogsError> {
//! let session = SessionInfo::new("loopback", "sim");
//! let path = logs::default_log_path(&session, std::time::SystemTime::now())?;
//! let recorder = Recorder::create(&path, &session, RecorderOptions::default(), MonotonicClock::new())?;
//! let sensors = Topic::<SensorFrame>::new("/robot/sensors");
//! recorder.try_record(&sensors, &SensorFrame::default());
//! recorder.mark_key_event(); // a fall: flush and fsync now
//! let report = recorder.finish()?;
//! println!("{} messages in {}", report.messages_written, report.path.display());
//! # Ok(()) }
//! ```

pub mod clock;
pub mod error;
pub mod event;
pub mod parts;
pub mod reader;
pub mod recorder;
pub mod schema;
pub mod session;
pub mod topic;

pub use clock::{FIXED_EPOCH_UNIX_NS, LogClock, MonotonicClock, PublishTimeMapper, VirtualClock};
pub use error::LogsError;
pub use event::{LogEvent, LogLevel};
pub use parts::{part_path, session_parts};
pub use reader::{
    CSV_RECORD_COLUMNS, CheckReport, CutOptions, CutReport, ExportFormat, LogIndex, LogInfo, Overwrite,
    RecordedMessage, RecoveryReport, StartupRecovery, Window, check, check_output, cut, cut_with,
    default_recovery_path, export, export_to_file, info, info_file, is_finished, recover,
    recover_unfinished_in, recover_with,
};
pub use recorder::{
    EVENTS_TOPIC, FinishHandle, FinishReport, MessageTime, Recorded, Recorder, RecorderAlert,
    RecorderOptions, RecorderStats, Retention, Rotation, is_being_recorded,
};
pub use session::{
    LoadedFile, SessionInfo, default_log_dir, default_log_path, session_file_name, unused_path,
};
pub use topic::Topic;
