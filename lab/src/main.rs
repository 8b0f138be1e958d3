//! The `lab` binary: the research tools on their own (`station` offers the same ones as subcommands).

use std::process::ExitCode;

use clap::Parser;
use lab::LabCommand;
use session::signals::Terminal;

/// Research tools of the NAO station: data sets, trials, demonstrations, models and policies.
#[derive(Debug, Parser)]
#[command(name = "lab", version, about, long_about = None, propagate_version = true)]
struct LabCli {
    #[command(subcommand)]
    command: LabCommand,
}

fn main() -> ExitCode {
    let cli = LabCli::parse();
    // Lockstep tools record logs; a SIGINT or SIGTERM finishes the open one before exiting.
    if cli.command.records_logs()
        && let Err(error) = session::signals::watch_signals(Terminal::Untouched)
    {
        eprintln!("lab: cannot watch for signals ({error}); a kill leaves an unfinished log");
    }
    match cli.command.run() {
        Ok(code) => code,
        Err(error) => {
            eprintln!("lab: {error}");
            ExitCode::FAILURE
        }
    }
}
