//! The long soak as a command (not run in CI): `cargo run -p tests --release --example soak -- --seconds N`
//! (default 3600). It runs the real-time loopback session of `tests/tests/soak_support` and prints panics,
//! memory growth, missed agent cycles and round-trip figures; it exits non-zero if a panic happened,
//! memory grew by 10 % or more, or a command failed.

#[path = "../tests/soak_support/mod.rs"]
mod soak_support;

use std::process::ExitCode;
use std::time::Duration;

fn seconds(arguments: &[String]) -> Result<u64, String> {
    match arguments {
        [] => Ok(3600),
        [flag, value] if flag == "--seconds" => value
            .parse()
            .map_err(|error| format!("--seconds {value}: {error}")),
        _ => Err(format!("usage: soak [--seconds N] (got {arguments:?})")),
    }
}

fn main() -> ExitCode {
    let arguments: Vec<String> = std::env::args().skip(1).collect();
    let seconds = match seconds(&arguments) {
        Ok(seconds) => seconds,
        Err(message) => {
            eprintln!("soak: {message}");
            return ExitCode::from(2);
        }
    };
    match soak_support::run(Duration::from_secs(seconds)) {
        Ok(report) => {
            println!("{report}");
            if report.panics == 0 && report.rss_growth_percent() < 10.0 && report.failed_commands == 0 {
                ExitCode::SUCCESS
            } else {
                eprintln!("soak: FAILED");
                ExitCode::FAILURE
            }
        }
        Err(message) => {
            eprintln!("soak: {message}");
            ExitCode::FAILURE
        }
    }
}
