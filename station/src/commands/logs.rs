//! `station logs`: review, check, recover, export, cut and replay MCAP logs.

use std::path::PathBuf;

use clap::{Args, Subcommand};

use super::{CommandResult, not_available};

/// Arguments of `station logs`.
#[derive(Debug, Args)]
pub struct LogsArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: LogsAction,
}

/// `station logs` actions.
#[derive(Debug, Subcommand)]
pub enum LogsAction {
    /// Topics, counts, rates, duration, gaps, events and whether the file is finished.
    Info {
        /// The log.
        file: PathBuf,
        /// Print one JSON object.
        #[arg(long)]
        json: bool,
    },
    /// Check a file's integrity.
    Check {
        /// The log.
        file: PathBuf,
    },
    /// Write a valid, indexed, finished copy of an unfinished file.
    Recover {
        /// The log.
        file: PathBuf,
        /// Output file (default: next to the input).
        #[arg(short = 'o', long)]
        out: Option<PathBuf>,
    },
    /// Export one topic as CSV or JSON lines.
    Export {
        /// The log.
        file: PathBuf,
        /// Topic name.
        #[arg(long)]
        topic: String,
        /// `csv` or `jsonl`.
        #[arg(long, default_value = "jsonl")]
        format: String,
        /// Start, seconds from the beginning.
        #[arg(long)]
        from: Option<f64>,
        /// End, seconds from the beginning.
        #[arg(long)]
        to: Option<f64>,
    },
    /// Write a small finished file with a time window, for sharing.
    Cut {
        /// The log.
        file: PathBuf,
        /// Start, seconds from the beginning.
        #[arg(long)]
        from: f64,
        /// End, seconds from the beginning.
        #[arg(long)]
        to: f64,
        /// Output file.
        #[arg(short = 'o', long)]
        out: PathBuf,
    },
    /// Feed the recorded inputs through the current core.
    Replay {
        /// The log.
        file: PathBuf,
        /// Compare every recomputed output with the recorded one.
        #[arg(long)]
        verify: bool,
        /// Playback speed.
        #[arg(long, default_value_t = 1.0)]
        speed: f64,
    },
}

/// Run `station logs`.
pub fn run(_args: LogsArgs) -> CommandResult {
    not_available("logs")
}
