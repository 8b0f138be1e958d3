//! `station logs`: review, check, recover, export, cut and replay MCAP logs.
//!
//! No subcommand overwrites a file unless told: an output that exists is refused without `--force`, an
//! output that is the input is refused always, and files are written through a temporary file renamed
//! into place. Exit status: 0 done, 1 a failure while working (a file that is not MCAP, a damaged log),
//! 2 refused arguments (including those refusals).

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};

use super::CommandResult;

/// How recordings split and how many parts they keep: flags of every `station` command that records.
#[derive(Debug, Clone, Args)]
pub struct RecordingArgs {
    /// Continue a recording in a new part (`…-part0002.mcap`) once its file reaches this many MB; 0 never.
    #[arg(long, value_name = "MB", default_value_t = 512, global = true)]
    pub split_size: u64,
    /// Continue a recording in a new part after this many minutes; 0 never.
    #[arg(long, value_name = "MINUTES", default_value_t = 30, global = true)]
    pub split_minutes: u64,
    /// Keep at most this many parts of a recording, deleting the oldest (never the one being written).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..), global = true)]
    pub keep_parts: Option<u64>,
    /// Keep at most this many MB of a recording's parts, deleting the oldest (never the one being written).
    #[arg(long, value_name = "MB", value_parser = clap::value_parser!(u64).range(1..), global = true)]
    pub keep_size: Option<u64>,
}

impl RecordingArgs {
    /// The recorder settings these flags give.
    pub fn options(&self) -> logs::RecorderOptions {
        const MB: u64 = 1024 * 1024;
        logs::RecorderOptions {
            rotation: logs::Rotation {
                max_bytes: (self.split_size > 0).then(|| self.split_size.saturating_mul(MB)),
                max_duration: (self.split_minutes > 0)
                    .then(|| std::time::Duration::from_secs(self.split_minutes.saturating_mul(60))),
            },
            retention: logs::Retention {
                max_total_bytes: self.keep_size.map(|size| size.saturating_mul(MB)),
                max_parts: self
                    .keep_parts
                    .map(|parts| usize::try_from(parts).unwrap_or(usize::MAX)),
            },
            ..logs::RecorderOptions::default()
        }
    }
}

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
        /// Output file (default: `X.recovered.mcap` next to the input).
        #[arg(short = 'o', long)]
        out: Option<PathBuf>,
        /// Replace the output if it exists (never the input itself).
        #[arg(long)]
        force: bool,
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
        /// Write to this file instead of standard output.
        #[arg(short = 'o', long)]
        out: Option<PathBuf>,
        /// Replace the output file if it exists (never the input itself).
        #[arg(long)]
        force: bool,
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
        /// Replace the output if it exists (never the input itself).
        #[arg(long)]
        force: bool,
    },
    /// Copy the agents' own logs from robots of the inventory (over ssh; docs/fleet.md).
    Fetch(super::logs_fetch::FetchArgs),
    /// Feed the recorded inputs through the current core.
    Replay {
        /// The log.
        file: PathBuf,
        /// Compare every recomputed output with the recorded one.
        #[arg(long)]
        verify: bool,
    },
}

/// Run `station logs`. A refused argument (an output that exists or is the input, a bad window, an
/// unknown topic) exits with status 2, as clap's own refusals do; other errors with 1.
pub fn run(args: LogsArgs) -> CommandResult {
    match run_action(args.action) {
        Err(error) if is_bad_arguments(error.as_ref()) => {
            eprintln!("station: {error}");
            Ok(ExitCode::from(2))
        }
        other => other,
    }
}

fn is_bad_arguments(error: &(dyn std::error::Error + Send + Sync + 'static)) -> bool {
    if let Some(error) = error.downcast_ref::<logs::LogsError>() {
        return error.is_bad_arguments();
    }
    matches!(
        error.downcast_ref::<crate::replay::ReplayError>(),
        Some(crate::replay::ReplayError::Logs(error)) if error.is_bad_arguments()
    )
}

/// The topics `logs cut` carries from before its window so that replay works on the cut: the configuration
/// the core is rebuilt from (recorded once at the start) and the sensor frame the window's first step saw.
pub fn carried_topics() -> Vec<String> {
    let topics = crate::topics::Topics::default();
    vec![
        topics.config.name().to_string(),
        topics.sensors.name().to_string(),
    ]
}

fn overwrite(force: bool) -> logs::Overwrite {
    if force {
        logs::Overwrite::Replace
    } else {
        logs::Overwrite::Refuse
    }
}

fn run_action(action: LogsAction) -> CommandResult {
    match action {
        LogsAction::Fetch(args) => super::logs_fetch::run(args),
        LogsAction::Info { file, json } => {
            let report = logs::info(&file)?;
            let text = if json {
                format!("{}\n", serde_json::to_string_pretty(&report)?)
            } else {
                report.to_string()
            };
            write_stdout(&text)?;
            Ok(ExitCode::SUCCESS)
        }
        LogsAction::Check { file } => {
            let report = logs::check(&file)?;
            println!(
                "{}: {} messages in {} chunks, {}",
                file.display(),
                report.messages,
                report.chunks,
                if report.finished { "finished" } else { "unfinished" }
            );
            for problem in &report.problems {
                println!("  problem: {problem}");
            }
            if report.is_ok() {
                println!("ok");
                Ok(ExitCode::SUCCESS)
            } else {
                Ok(ExitCode::FAILURE)
            }
        }
        LogsAction::Recover { file, out, force } => {
            let out = out.unwrap_or_else(|| logs::default_recovery_path(&file));
            let report = logs::recover_with(&file, &out, overwrite(force))?;
            println!("{report}");
            for (topic, count) in &report.per_topic {
                println!("  {topic}: {count}");
            }
            Ok(ExitCode::SUCCESS)
        }
        LogsAction::Export {
            file,
            topic,
            format,
            from,
            to,
            out,
            force,
        } => {
            let format: logs::ExportFormat = match format.parse() {
                Ok(format) => format,
                Err(message) => {
                    eprintln!("station: {message}");
                    return Ok(ExitCode::from(2));
                }
            };
            let window = logs::Window {
                from_s: from,
                to_s: to,
            };
            if let Some(out) = out {
                let rows = logs::export_to_file(&file, &topic, format, window, &out, overwrite(force))?;
                eprintln!("exported {rows} messages of {topic} to {}", out.display());
                return Ok(ExitCode::SUCCESS);
            }
            let stdout = std::io::stdout();
            let mut out = std::io::BufWriter::new(stdout.lock());
            let rows = logs::export(&file, &topic, format, window, &mut out)?;
            out.flush()?;
            eprintln!("exported {rows} messages of {topic}");
            Ok(ExitCode::SUCCESS)
        }
        LogsAction::Cut {
            file,
            from,
            to,
            out,
            force,
        } => {
            let window = logs::Window {
                from_s: Some(from),
                to_s: Some(to),
            };
            let options = logs::CutOptions {
                overwrite: overwrite(force),
                carry: carried_topics(),
            };
            let report = logs::cut_with(&file, window, &out, &options)?;
            println!(
                "wrote {} messages ({} carried from before the window for replay, {} bytes) to {}",
                report.messages,
                report.carried,
                report.bytes,
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        LogsAction::Replay { file, verify } => replay(&file, verify),
    }
}

/// Print to stdout; a reader that went away (`| head`) is not an error, and never a panic.
fn write_stdout(text: &str) -> std::io::Result<()> {
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(error) if error.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other,
    }
}

/// `logs replay`: recompute the core's decisions from the recorded inputs, as fast as it can (there is
/// nothing to watch; paced playback is the review mode's, `station --replay FILE`).
fn replay(file: &std::path::Path, verify: bool) -> CommandResult {
    let report = crate::replay::verify(file)?;
    println!("{}: {} steps recomputed", file.display(), report.steps);
    if !verify {
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{} divergences, {} unmatched records",
        report.divergences, report.unmatched
    );
    if let Some(first) = &report.first_divergence {
        println!("first divergence: {first}");
    }
    Ok(if report.divergences == 0 && report.unmatched == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
