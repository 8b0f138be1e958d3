//! Installed binaries run anywhere. `cargo install` puts `station` and `agent` in a temporary root; they
//! then run from an empty directory with an empty home directory (no source tree, no calibration files,
//! no user config) on what is built into them: the operator UI starts on the simulator in an 80×24
//! terminal, `run`, `trial --runs 1`, `collect --sets 1` and `tdsm eval` work, terrain recognition is on
//! with the embedded model, and the start-up lines say so. A broken override, by flag or in the user's
//! calibration directory, is refused with the file named.
//!
//! The install reuses the workspace's debug build (`--debug` into the same target directory), so after
//! `cargo build --workspace --bins` it links and copies rather than compiling for minutes.

// Helpers outside #[test] functions fail the test loudly, as the tests themselves do.
#![allow(clippy::panic)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use std::time::Duration;

use tests::tmux::{Tmux, shell_quote, wait_for_file};

/// The root `cargo install` wrote `bin/station` and `bin/agent` into.
fn installed() -> &'static Path {
    static ROOT: OnceLock<PathBuf> = OnceLock::new();
    ROOT.get_or_init(|| {
        let root = fresh_directory("install-root");
        for package in ["station", "agent"] {
            install(package, &root);
        }
        root
    })
}

/// The workspace's target directory, from this test's own path (`target/<profile>/deps/<test>`).
fn target_directory() -> PathBuf {
    let executable = std::env::current_exe().expect("the test's own path");
    executable
        .ancestors()
        .nth(3)
        .map(Path::to_path_buf)
        .unwrap_or_else(|| panic!("unexpected test path {}", executable.display()))
}

fn install(package: &str, root: &Path) {
    let workspace = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let output = Command::new(cargo)
        .current_dir(&workspace)
        .env("CARGO_TARGET_DIR", target_directory())
        .args(["install", "--path", package, "--root"])
        .arg(root)
        .args(["--debug", "--offline", "--locked", "--quiet"])
        .output()
        .unwrap_or_else(|error| panic!("cargo install --path {package}: {error}"));
    assert!(
        output.status.success(),
        "cargo install --path {package} failed:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
}

fn fresh_directory(name: &str) -> PathBuf {
    let directory = std::env::temp_dir().join(format!("install-anywhere-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(&directory).expect("scratch directory");
    directory
}

/// An empty working directory and an empty home, so neither a source tree nor a user's files can help.
struct Sandbox {
    work: PathBuf,
    home: PathBuf,
}

impl Sandbox {
    fn new(name: &str) -> Sandbox {
        Sandbox {
            work: fresh_directory(&format!("{name}-work")),
            home: fresh_directory(&format!("{name}-home")),
        }
    }

    /// The user's calibration directory under this home (`directories` on Linux).
    fn user_calibration(&self) -> PathBuf {
        self.home.join(".config/nao-station/calibration")
    }

    fn command(&self, binary: &str) -> Command {
        let mut command = Command::new(installed().join("bin").join(binary));
        command
            .current_dir(&self.work)
            .env("HOME", &self.home)
            .env("XDG_CONFIG_HOME", self.home.join(".config"))
            .env("XDG_DATA_HOME", self.home.join(".local/share"))
            .env_remove("XDG_CACHE_HOME");
        command
    }

    fn station(&self, arguments: &[&str]) -> Output {
        self.command("station")
            .args(arguments)
            .output()
            .unwrap_or_else(|error| panic!("installed station {arguments:?}: {error}"))
    }

    /// Run the installed station, which must succeed; returns stdout and stderr.
    fn station_ok(&self, arguments: &[&str]) -> (String, String) {
        let output = self.station(arguments);
        let stdout = String::from_utf8_lossy(&output.stdout).into_owned();
        let stderr = String::from_utf8_lossy(&output.stderr).into_owned();
        assert!(
            output.status.success(),
            "station {arguments:?} failed ({}):\n{stderr}",
            output.status
        );
        (stdout, stderr)
    }
}

impl Drop for Sandbox {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.work);
        let _ = std::fs::remove_dir_all(&self.home);
    }
}

const EMBEDDED_MODEL: &str = "station: terrain model: embedded default (built into this binary";
/// The operator UI walks the ordinary timing, whose model is its own file (docs/tdsm.md, "Slots and timing").
const EMBEDDED_ORDINARY_MODEL: &str =
    "station: terrain model (ordinary timing): embedded default (built into this binary";
const EMBEDDED_GAITS: &str = "station: gait database: embedded default (built into this binary";

#[test]
fn installed_batch_commands_work_from_an_empty_directory_with_recognition_on() {
    let sandbox = Sandbox::new("batch");

    // Paper timing is the one the shipped model classifies: phases scored means recognition ran.
    let (stdout, stderr) = sandbox.station_ok(&[
        "run",
        "--timing",
        "paper",
        "--terrain",
        "flat",
        "--duration",
        "20",
        "--no-record",
        "--json",
    ]);
    assert!(stderr.contains(EMBEDDED_GAITS), "{stderr}");
    assert!(stderr.contains(EMBEDDED_MODEL), "{stderr}");
    let summary: serde_json::Value = serde_json::from_str(&stdout).expect("one JSON object from run");
    let phases = summary["online"]["phases"].as_u64().unwrap_or(0);
    assert!(
        phases > 0,
        "no phase was classified, recognition is off: {summary}"
    );

    let (stdout, stderr) = sandbox.station_ok(&[
        "trial",
        "--method",
        "hand-tuned",
        "--runs",
        "1",
        "--limit",
        "3",
        "--json",
    ]);
    assert!(
        stderr.contains("station: walk cycle: embedded default")
            && stderr.contains("station: hand-tuned policy: embedded default"),
        "{stderr}"
    );
    let report: serde_json::Value = serde_json::from_str(stdout.trim()).expect("one JSON line from trial");
    assert_eq!(report["runs"].as_array().map(Vec::len), Some(1), "{report}");

    let (stdout, _) = sandbox.station_ok(&[
        "collect",
        "--sets",
        "1",
        "--terrains",
        "flat",
        "--gaits",
        "flat",
        "--periods",
        "2",
        "--out",
        "sets",
    ]);
    assert!(stdout.contains("1 data sets in sets"), "{stdout}");

    let (stdout, stderr) = sandbox.station_ok(&[
        "tdsm",
        "eval",
        "--logs",
        "sets",
        "--split",
        "all",
        "--png",
        "per_phase.png",
        "--json",
    ]);
    assert!(stderr.contains(EMBEDDED_MODEL), "{stderr}");
    let evaluation: serde_json::Value = serde_json::from_str(&stdout).expect("one JSON object from eval");
    assert!(evaluation["accuracy"].as_f64().is_some(), "{evaluation}");
    let png = std::fs::read(sandbox.work.join("per_phase.png")).expect("the per-phase PNG");
    assert!(png.starts_with(b"\x89PNG"), "the embedded font drew no PNG");

    let help = sandbox
        .command("agent")
        .arg("--help")
        .output()
        .expect("installed agent --help");
    assert!(help.status.success(), "{}", String::from_utf8_lossy(&help.stderr));
    assert!(String::from_utf8_lossy(&help.stdout).contains("--body"));
}

#[test]
fn installed_operator_ui_starts_on_the_simulator_in_an_80_by_24_terminal() {
    let sandbox = Sandbox::new("ui");
    let station = installed().join("bin/station");
    let status_file = sandbox.work.join("exit-status");
    let stderr_file = sandbox.home.join("stderr.txt");
    let command = format!(
        "cd {work} && env HOME={home} XDG_CONFIG_HOME={home}/.config XDG_DATA_HOME={home}/.local/share \
         {station} --terrain flat 2> {stderr}; echo \"exit=$?\" > {status}",
        work = shell_quote(&sandbox.work),
        home = shell_quote(&sandbox.home),
        station = shell_quote(&station),
        stderr = shell_quote(&stderr_file),
        status = shell_quote(&status_file),
    );
    let tmux = Tmux::start("nao-install-ui", 80, 24, &command).expect("tmux session");
    // "SIMULATOR" is the session kind; a battery reading comes only from the simulator's sensor frames.
    let (linked, _, screen) = tmux.wait_for(Duration::from_secs(30), |screen| {
        screen.contains("SIMULATOR") && screen.contains("battery ")
    });
    assert!(
        linked,
        "the simulator session did not come up within 30 s:\n{screen}\nstderr:\n{}",
        std::fs::read_to_string(&stderr_file).unwrap_or_default()
    );
    tmux.keys(&["q"]).expect("send keys");
    // A disarmed station may still ask; answer it.
    let (_, _, screen) = tmux.wait_for(Duration::from_secs(2), |screen| screen.contains("Quit anyway?"));
    if screen.contains("Quit anyway?") {
        tmux.keys(&["y"]).expect("send keys");
    }
    let status = wait_for_file(&status_file, Duration::from_secs(15));
    assert_eq!(status.trim(), "exit=0", "screen:\n{}", tmux.screen());
    let stderr = std::fs::read_to_string(&stderr_file).unwrap_or_default();
    assert!(stderr.contains(EMBEDDED_ORDINARY_MODEL), "{stderr}");
}

#[test]
fn a_broken_gait_database_override_is_refused_with_the_file_named() {
    let sandbox = Sandbox::new("broken");
    std::fs::write(sandbox.work.join("broken.json"), "{ \"kind\": ").expect("write the broken file");
    let output = sandbox.station(&[
        "run",
        "--gait-database",
        "broken.json",
        "--duration",
        "1",
        "--no-record",
    ]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("gait database file given on the command line") && stderr.contains("broken.json"),
        "{stderr}"
    );

    let missing = sandbox.station(&[
        "run",
        "--gait-database",
        "missing.json",
        "--duration",
        "1",
        "--no-record",
    ]);
    let stderr = String::from_utf8_lossy(&missing.stderr);
    assert_eq!(missing.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("missing.json"), "{stderr}");

    // Before the subcommand the flag counts too.
    let top_level = sandbox.station(&[
        "--gait-database",
        "broken.json",
        "run",
        "--duration",
        "1",
        "--no-record",
    ]);
    let stderr = String::from_utf8_lossy(&top_level.stderr);
    assert_eq!(top_level.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("broken.json"), "{stderr}");

    let user = sandbox.user_calibration().join("gaits.json");
    std::fs::create_dir_all(sandbox.user_calibration()).expect("user calibration directory");
    std::fs::write(&user, "not json at all").expect("write the broken override");
    let output = sandbox.station(&["run", "--duration", "1", "--no-record"]);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("override in the user config directory")
            && stderr.contains(&user.display().to_string()),
        "{stderr}"
    );
    assert!(
        !stderr.contains("station: gait database: embedded default"),
        "fell back to the default: {stderr}"
    );
}
