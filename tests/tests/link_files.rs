//! Private files whatever the umask: the real tools (`station pair`, `agent --print-fingerprint`,
//! `agent --trust`, `agent --revoke`) run under umask 000 and create keys, certificates and trust lists
//! 0600 in directories 0700, the missing parents included, and leave no temporary file behind. Every edit
//! keeps the trust files' comments, blank lines and order. Before, under umask 000 these were 0666 and
//! 0777, so any local user could add a fingerprint, and the next `--accept` deleted the comments.

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh directory under the temp dir (not created: the tools must create it).
fn scratch(name: &str) -> PathBuf {
    let directory = std::env::temp_dir().join(format!("nao-link-files-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    directory
}

/// Run `binary` with `arguments` under umask 000 (through `sh`, since the umask is inherited).
fn under_umask_000(binary: &str, arguments: &[&str]) -> Output {
    let path = tests::binary(binary).expect("binary built");
    let output = Command::new("sh")
        .arg("-c")
        .arg("umask 000 && exec \"$@\"")
        .arg("sh")
        .arg(path)
        .args(arguments)
        .output()
        .expect("sh runs");
    assert!(
        output.status.success(),
        "{binary} {arguments:?} failed: {}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

fn mode(path: &Path) -> u32 {
    std::fs::metadata(path)
        .expect("the file exists")
        .permissions()
        .mode()
        & 0o7777
}

/// Every entry under `directory` (itself included) with its mode.
fn modes(directory: &Path) -> Vec<(PathBuf, u32)> {
    let mut found = vec![(directory.to_owned(), mode(directory))];
    for entry in std::fs::read_dir(directory).expect("lists") {
        let path = entry.expect("entry").path();
        if path.is_dir() {
            found.extend(modes(&path));
        } else {
            found.push((path.clone(), mode(&path)));
        }
    }
    found
}

fn text(path: &Path) -> String {
    std::fs::read_to_string(path).expect("the trust file reads")
}

#[test]
fn the_tools_create_private_files_under_umask_000_and_keep_comments() {
    let root = scratch("umask");
    // Two missing levels above each config directory, as `~/.config/nao-agent` on a fresh account.
    let agent_directory = root.join("agent-home/.config/nao-agent");
    let station_directory = root.join("station-home/.config/nao-station");
    let agent = agent_directory.to_str().expect("utf-8 path");
    let station = station_directory.to_str().expect("utf-8 path");

    let printed = under_umask_000("agent", &["--print-fingerprint", "--config-dir", agent]);
    let agent_fingerprint = String::from_utf8_lossy(&printed.stdout).trim().to_owned();
    let paired = under_umask_000(
        "station",
        &["pair", "--config-dir", station, "--accept", &agent_fingerprint],
    );
    let station_fingerprint = String::from_utf8_lossy(&paired.stdout)
        .lines()
        .find_map(|line| line.strip_prefix("station fingerprint: ").map(str::to_owned))
        .expect("pair prints the station's fingerprint");
    under_umask_000("agent", &["--trust", &station_fingerprint, "--config-dir", agent]);

    let mut checked = 0;
    for top in [root.join("agent-home"), root.join("station-home")] {
        for (path, found) in modes(&top) {
            let name = path.file_name().map(|name| name.to_string_lossy().into_owned());
            assert!(
                !name.is_some_and(|name| name.ends_with(".tmp")),
                "a temporary file was left behind: {}",
                path.display()
            );
            let wanted = if path.is_dir() { 0o700 } else { 0o600 };
            assert_eq!(
                found,
                wanted,
                "{} is {found:04o}, not {wanted:04o}",
                path.display()
            );
            checked += 1;
        }
    }
    // 3 directories and key, certificate, trust list on each side.
    assert_eq!(checked, 12, "not every file was created");
    println!("LINK-FILES: under umask 000, {checked} files and directories created 0600/0700");

    // Comments, blank lines and order survive the station's `--accept` and `--revoke` ...
    let other_agent = "ab".repeat(32);
    let agents = station_directory.join("trusted-agents.txt");
    let written = format!("# the lab robots\n\n{agent_fingerprint}  # nao-3, bench\n# end of list\n");
    std::fs::write(&agents, &written).expect("writes");
    under_umask_000(
        "station",
        &["pair", "--config-dir", station, "--accept", &other_agent],
    );
    assert_eq!(text(&agents), format!("{written}{other_agent}\n"));
    under_umask_000(
        "station",
        &["pair", "--config-dir", station, "--revoke", &agent_fingerprint],
    );
    assert_eq!(
        text(&agents),
        format!("# the lab robots\n\n# end of list\n{other_agent}\n")
    );
    assert_eq!(mode(&agents), 0o600);

    // ... and the agent's `--trust` and `--revoke`.
    let stations = agent_directory.join("trusted-stations.txt");
    let other_station = "cd".repeat(32);
    let written = format!("# operators\n{station_fingerprint} alice\n\n");
    std::fs::write(&stations, &written).expect("writes");
    under_umask_000("agent", &["--trust", &other_station, "--config-dir", agent]);
    assert_eq!(text(&stations), format!("{written}{other_station}\n"));
    under_umask_000(
        "agent",
        &["--revoke", &station_fingerprint, "--config-dir", agent],
    );
    assert_eq!(text(&stations), format!("# operators\n\n{other_station}\n"));
    assert_eq!(mode(&stations), 0o600);
    let _ = std::fs::remove_dir_all(&root);
}

#[test]
fn pair_refuses_a_certificate_that_does_not_parse_and_names_it() {
    let root = scratch("garbage");
    let station = root.to_str().expect("utf-8 path");
    under_umask_000("station", &["pair", "--config-dir", station]);
    let certificate = root.join("station-certificate.der");
    std::fs::write(&certificate, b"garbage, not DER").expect("writes");
    let output = Command::new(tests::binary("station").expect("binary"))
        .args(["pair", "--config-dir", station])
        .output()
        .expect("station runs");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "garbage accepted: {stdout}");
    assert!(
        !stdout.contains("station fingerprint"),
        "a fingerprint of garbage was printed: {stdout}"
    );
    assert!(
        stderr.contains(&certificate.display().to_string()) && stderr.contains("not a DER X.509 certificate"),
        "{stderr}"
    );
    println!("PAIR-GARBAGE: {}", stderr.trim());
    let _ = std::fs::remove_dir_all(&root);
}
