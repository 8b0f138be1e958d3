//! End-to-end tests that span processes and crates: loopback, determinism, watchdog, lossy link, LoLA golden
//! bytes, crash and recovery. Unit tests live next to their code; this package only holds what needs more
//! than one crate or a real process.

pub mod fault_proxy;
pub mod tmux;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The path of a workspace binary (`station`, `agent`, `sim`) built into the same target directory as the
/// running test. `./x test` builds them before the tests run; a missing binary is reported with the
/// command that builds it.
pub fn binary(name: &str) -> Result<PathBuf, String> {
    let test_executable = std::env::current_exe().map_err(|error| format!("current_exe: {error}"))?;
    // target/<profile>/deps/<test> → target/<profile>/<name>
    let profile_dir = test_executable
        .parent()
        .and_then(|deps| deps.parent())
        .ok_or_else(|| format!("unexpected test path {}", test_executable.display()))?;
    let path = profile_dir.join(name);
    if path.exists() {
        Ok(path)
    } else {
        Err(format!(
            "{} not found: run `cargo build --workspace --bins` first",
            path.display()
        ))
    }
}

/// Read `files` with the second implementation: Python's `mcap` package and `jsonschema`, through
/// `tests/python/check_mcap.py`, which decodes every message and validates it against its channel's schema.
/// Returns whether it passed and everything it printed.
pub fn python_mcap_check(files: &[&Path]) -> (bool, String) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("python/check_mcap.py");
    let output = Command::new("python3").arg(&script).args(files).output();
    match output {
        Ok(output) => (
            output.status.success(),
            format!(
                "{}{}",
                String::from_utf8_lossy(&output.stdout),
                String::from_utf8_lossy(&output.stderr)
            ),
        ),
        Err(error) => (
            false,
            format!("python3 must be installed (./x test installs ci/requirements.txt): {error}"),
        ),
    }
}
