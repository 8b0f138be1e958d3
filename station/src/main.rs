//! The `station` binary: parse the command line and hand over to the subcommand or the operator UI.

use std::process::ExitCode;

use station::cli::{self, Command};
use station::commands::{self, CommandResult};

fn main() -> ExitCode {
    let cli = cli::parse();
    let result: CommandResult = match cli.command {
        Some(Command::Run(args)) => commands::run::run(args),
        Some(Command::Collect(args)) => commands::collect::run(args),
        Some(Command::Tdsm(args)) => commands::tdsm::run(args),
        Some(Command::Policy(args)) => commands::policy::run(args),
        Some(Command::Demonstrate(args)) => commands::demonstrate::run(args),
        Some(Command::Trial(args)) => commands::trial::run(args),
        Some(Command::Logs(args)) => commands::logs::run(args),
        Some(Command::Pair(args)) => commands::pair::run(args),
        Some(Command::Pad(args)) => commands::pad::run(args),
        None => station::runtime::operator_session(&cli),
    };
    match result {
        Ok(code) => code,
        Err(error) => {
            eprintln!("station: {error}");
            ExitCode::FAILURE
        }
    }
}
