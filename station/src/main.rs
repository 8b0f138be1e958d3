//! The `station` binary: parse the command line and hand over to the subcommand or the operator UI.

use std::process::ExitCode;

use station::cli::{self, Command};
use station::commands::{self, CommandResult};
use station::runtime::signals::Terminal;

/// Rust ignores SIGPIPE, so `println!` into a closed pipe (`station logs info F | head`) panics. A reader
/// that stopped reading is not an error of ours: leave quietly with the shell's status for SIGPIPE (141),
/// as a C tool killed by the signal would. Any other panic keeps the default report.
fn exit_quietly_on_broken_pipe() {
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or_default();
        if message.contains("Broken pipe") {
            std::process::exit(141);
        }
        default_hook(info);
    }));
}

fn main() -> ExitCode {
    exit_quietly_on_broken_pipe();
    let cli = cli::parse();
    session::record::set_recording_options(cli.recording.options());
    let batch = matches!(cli.command, Some(Command::Run(_)))
        || matches!(&cli.command, Some(Command::Lab(tool)) if tool.records_logs());
    // Batch tools record lockstep logs; a SIGINT or SIGTERM finishes the open one before exiting.
    if batch && let Err(error) = station::runtime::signals::watch_signals(Terminal::Untouched) {
        eprintln!("station: cannot watch for signals ({error}); a kill leaves an unfinished log");
    }
    let result: CommandResult = match cli.command {
        Some(Command::Run(args)) => commands::run::run(args, |path, title, summary| {
            Ok(lab::tdsm::write_timeline_png(path, title, summary)?)
        }),
        Some(Command::Lab(tool)) => tool.run(),
        Some(Command::Logs(args)) => commands::logs::run(args),
        Some(Command::Pair(args)) => commands::pair::run(args),
        Some(Command::Pad(args)) => commands::pad::run(args),
        Some(Command::Deploy(args)) => commands::deploy::run(args),
        Some(Command::Discover(args)) => commands::discover::run(args),
        Some(Command::Fleet(args)) => commands::fleet::run(args),
        Some(Command::CalibrateImu(args)) => commands::calibrate_imu::run(args),
        None => station::runtime::operator_session(&cli),
    };
    match result {
        Ok(code) => code,
        Err(error) => {
            // One line: a refused argument exits 2, a runtime failure 1 (README, "Exit status").
            eprintln!("station: {error}");
            commands::failure_code(error.as_ref())
        }
    }
}
