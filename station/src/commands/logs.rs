//! `station logs`: review, check, recover, export, cut and replay MCAP logs.

use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Subcommand};

use super::CommandResult;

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
pub fn run(args: LogsArgs) -> CommandResult {
    match args.action {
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
        LogsAction::Recover { file, out } => {
            let out = out.unwrap_or_else(|| logs::default_recovery_path(&file));
            let report = logs::recover(&file, &out)?;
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
        } => {
            let format: logs::ExportFormat = format.parse()?;
            let window = logs::Window {
                from_s: from,
                to_s: to,
            };
            let stdout = std::io::stdout();
            let mut out = std::io::BufWriter::new(stdout.lock());
            let rows = logs::export(&file, &topic, format, window, &mut out)?;
            out.flush()?;
            eprintln!("exported {rows} messages of {topic}");
            Ok(ExitCode::SUCCESS)
        }
        LogsAction::Cut { file, from, to, out } => {
            let window = logs::Window {
                from_s: Some(from),
                to_s: Some(to),
            };
            let report = logs::cut(&file, window, &out)?;
            println!(
                "wrote {} messages ({} bytes) to {}",
                report.messages,
                report.bytes,
                out.display()
            );
            Ok(ExitCode::SUCCESS)
        }
        LogsAction::Replay { file, verify, speed } => replay(&file, verify, speed),
    }
}

/// Print to stdout; a reader that went away (`| head`) is not an error, and never a panic.
fn write_stdout(text: &str) -> std::io::Result<()> {
    match std::io::stdout().lock().write_all(text.as_bytes()) {
        Err(error) if error.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other,
    }
}

/// `logs replay`: recompute the core's decisions from the recorded inputs. Batch replay runs as fast as it
/// can; `--speed` only matters for the review UI, which paces playback.
fn replay(file: &std::path::Path, verify: bool, speed: f64) -> CommandResult {
    if !(speed.is_finite() && speed > 0.0) {
        return Err(format!("--speed {speed} must be a positive number").into());
    }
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
