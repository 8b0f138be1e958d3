//! The one error type of the `logs` crate. Every message names the file, topic or value involved.

use std::path::PathBuf;

/// What can go wrong while recording or reading a log.
#[derive(Debug, thiserror::Error)]
pub enum LogsError {
    /// A file could not be created, opened, read, written, renamed or synced.
    #[error("{operation} {path}: {source}")]
    Io {
        /// What was being done, e.g. "create log file".
        operation: &'static str,
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The MCAP library rejected a record or a file.
    #[error("MCAP {operation} in {path}: {source}")]
    Mcap {
        /// What was being done, e.g. "read summary".
        operation: &'static str,
        /// The file.
        path: PathBuf,
        /// The library's error.
        source: mcap::McapError,
    },
    /// The file has no summary or footer: it was not finished and must be recovered first.
    #[error("{path} was not finished (no summary): run `station logs recover` on it first")]
    Unfinished {
        /// The file.
        path: PathBuf,
    },
    /// The file does not start with the MCAP magic: it is not a log at all (random bytes, text, empty).
    #[error("{path}: not an MCAP file")]
    NotMcap {
        /// The file.
        path: PathBuf,
    },
    /// A tool's output already exists and the caller did not ask to replace it.
    #[error("{path} exists; pass --force to overwrite it, or choose another output")]
    OutputExists {
        /// The output.
        path: PathBuf,
    },
    /// A tool's output is one of its inputs (by path, symlink or hard link): writing would destroy it.
    #[error("output {output} is the input {input}; choose another output")]
    OutputIsInput {
        /// The output as given.
        output: PathBuf,
        /// The input as given.
        input: PathBuf,
    },
    /// Another process holds the file open for recording.
    #[error("{path} is being recorded by another process")]
    InUse {
        /// The file.
        path: PathBuf,
    },
    /// A message could not be turned into JSON.
    #[error("serialize a message for topic {topic}: {source}")]
    Serialize {
        /// The topic.
        topic: String,
        /// serde_json's error.
        source: serde_json::Error,
    },
    /// A topic was asked for that the file does not have.
    #[error("{path} has no topic {topic}")]
    UnknownTopic {
        /// The file.
        path: PathBuf,
        /// The topic that was asked for.
        topic: String,
    },
    /// A time window that is empty, negative or not a number.
    #[error("time window from {from} s to {to} s is not valid")]
    BadWindow {
        /// Start, seconds from the beginning of the log.
        from: f64,
        /// End, seconds from the beginning of the log.
        to: f64,
    },
    /// The user's data directory could not be found (no home directory).
    #[error("no data directory for this user (is HOME set?)")]
    NoDataDirectory,
    /// The recorder thread could not be started.
    #[error("start recorder thread for {path}: {source}")]
    Thread {
        /// The file being recorded.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The recorder thread has already stopped (finished, or stopped after a write error).
    #[error("recorder for {path} has stopped: {reason}")]
    Stopped {
        /// The file being recorded.
        path: PathBuf,
        /// Why it stopped.
        reason: String,
    },
    /// A directory or a set of files that is not the parts of one session.
    #[error("{path}: {reason}")]
    NotOneSession {
        /// The directory or file asked for.
        path: PathBuf,
        /// What is wrong, with the file names.
        reason: String,
    },
    /// The recorder's queue was full, so a one-off record (attachment, metadata) was not taken.
    #[error("recorder queue full: {what} not recorded")]
    QueueFull {
        /// What was not recorded.
        what: String,
    },
}

impl LogsError {
    /// Whether the error is a refusal of the arguments (exit status 2 on the command line), not a
    /// failure while working (status 1).
    pub fn is_bad_arguments(&self) -> bool {
        matches!(
            self,
            LogsError::OutputExists { .. }
                | LogsError::OutputIsInput { .. }
                | LogsError::BadWindow { .. }
                | LogsError::UnknownTopic { .. }
        )
    }

    /// Wrap an I/O error with the operation and file.
    pub fn io(operation: &'static str, path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        LogsError::Io {
            operation,
            path: path.into(),
            source,
        }
    }

    /// Wrap an MCAP error with the operation and file.
    pub fn mcap(operation: &'static str, path: impl Into<PathBuf>, source: mcap::McapError) -> Self {
        LogsError::Mcap {
            operation,
            path: path.into(),
            source,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_cross_threads_and_name_the_file() {
        fn send_sync<T: Send + Sync + std::error::Error + 'static>() {}
        send_sync::<LogsError>();
        let error = LogsError::io(
            "open log",
            "/tmp/x.mcap",
            std::io::Error::from(std::io::ErrorKind::NotFound),
        );
        assert!(error.to_string().starts_with("open log /tmp/x.mcap: "));
    }
}
