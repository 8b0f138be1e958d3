//! `station logs fetch ROBOT`: copy the agent's own log from a robot for review. On a NAO the agent logs
//! to the journal (docs/agent.md, "The robot's own log"), so the fetch saves `journalctl -u
//! nao-agent.service` as `journal.txt` and `agent --status` as `status.txt`, both over ssh, and copies the
//! robot's `log_dir` (if its inventory entry names one) with `scp -r` into `logs/`. Each robot's files go
//! to a directory of their own, named after the robot and the time.

use std::path::{Path, PathBuf};

use super::RobotEntry;
use super::ssh::{self, SshOptions, quote};

/// What one fetch wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Fetched {
    /// The directory holding the robot's files.
    pub directory: PathBuf,
    /// The files and directories written, relative to it, with their sizes in bytes (a directory: the
    /// sum of its files).
    pub items: Vec<(String, u64)>,
    /// Parts that could not be fetched, for the operator (the robot has no journal, no status file…).
    pub missing: Vec<String>,
}

fn size_of(path: &Path) -> u64 {
    match std::fs::metadata(path) {
        Ok(metadata) if metadata.is_dir() => std::fs::read_dir(path)
            .map(|entries| entries.flatten().map(|entry| size_of(&entry.path())).sum())
            .unwrap_or(0),
        Ok(metadata) => metadata.len(),
        Err(_) => 0,
    }
}

/// Fetch `robot`'s logs into `directory` (created; it must not exist yet).
pub fn fetch(robot: &RobotEntry, options: &SshOptions, directory: &Path) -> Result<Fetched, String> {
    if directory.exists() {
        return Err(format!("{} exists already; nothing fetched", directory.display()));
    }
    std::fs::create_dir_all(directory).map_err(|error| format!("{}: {error}", directory.display()))?;
    let sudo = if robot.sudo { "sudo -n " } else { "" };
    let journal = format!(
        "if command -v journalctl >/dev/null 2>&1; then {sudo}journalctl -u nao-agent.service --no-pager \
         -o short-iso-precise; else echo 'no journalctl on this robot' >&2; exit 3; fi"
    );
    let status = format!("{}/bin/agent --status", quote(&robot.home));
    let mut fetched = Fetched {
        directory: directory.to_owned(),
        items: Vec::new(),
        missing: Vec::new(),
    };
    // The first call also proves the robot is reachable: a refused ssh ends the fetch.
    for (name, script, required) in [("journal.txt", journal, false), ("status.txt", status, false)] {
        match ssh::run(options.ssh(robot, &script)) {
            Ok(text) => {
                let path = directory.join(name);
                std::fs::write(&path, text).map_err(|error| format!("{}: {error}", path.display()))?;
                fetched.items.push((name.to_owned(), size_of(&path)));
            }
            Err(ssh::RemoteError::Failed {
                status: 255, stderr, ..
            }) => {
                return Err(format!("robot {}: ssh failed: {stderr}", robot.name));
            }
            Err(error) if required => return Err(format!("robot {}: {name}: {error}", robot.name)),
            Err(error) => fetched.missing.push(format!("{name}: {error}")),
        }
    }
    if let Some(log_dir) = &robot.log_dir {
        let local = directory.join("logs");
        match ssh::run(options.copy_from(robot, log_dir, &local)) {
            Ok(_) => fetched.items.push(("logs/".to_owned(), size_of(&local))),
            Err(error) => fetched.missing.push(format!("{log_dir}: {error}")),
        }
    }
    Ok(fetched)
}
