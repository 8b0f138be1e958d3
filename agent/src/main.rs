//! The `agent` binary: see the library documentation.

fn main() -> std::process::ExitCode {
    eprintln!("agent: not available yet");
    std::process::ExitCode::from(3)
}
