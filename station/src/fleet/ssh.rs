//! The system OpenSSH client (`ssh`, `scp`) as the station's way onto a robot.
//!
//! Why the system client and not an SSH crate: the team's own `~/.ssh/config` (aliases, `IdentityFile`,
//! `ProxyJump`, `ControlMaster`), its `ssh-agent`, its `known_hosts` and its hardware keys all work
//! unchanged, host keys are checked exactly as the operator's own `ssh` checks them, and the station adds
//! no second SSH and crypto implementation to audit. Every command runs with `BatchMode=yes`, so a
//! missing key or an unknown host key fails at once with ssh's own message instead of waiting for a
//! password nobody types.

use std::ffi::OsString;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use super::inventory::RobotEntry;

/// Options every ssh and scp call gets.
#[derive(Debug, Clone, Default)]
pub struct SshOptions {
    /// `ssh -F FILE`: an ssh configuration file instead of `~/.ssh/config`.
    pub config: Option<PathBuf>,
    /// Seconds ssh waits for the TCP connection (`ConnectTimeout`).
    pub connect_timeout_s: u32,
    /// A directory for connection sharing (`ControlPath=DIR/%C`): one SSH connection per robot carries
    /// every command of a deploy ([`SshOptions::open_master`]), instead of a handshake per command.
    pub control_dir: Option<PathBuf>,
}

/// A remote command or copy that failed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum RemoteError {
    /// `ssh` or `scp` could not be started.
    #[error("cannot run {program}: {error}")]
    Spawn {
        /// The program.
        program: String,
        /// Why.
        error: String,
    },
    /// It ran and failed.
    #[error("{program} exited with status {status}: {stderr}")]
    Failed {
        /// The program.
        program: String,
        /// Its exit status (-1 for a signal).
        status: i32,
        /// The last lines it wrote to stderr.
        stderr: String,
    },
}

impl SshOptions {
    fn common(&self, command: &mut Command, port_flag: &str, robot: &RobotEntry) {
        if let Some(config) = &self.config {
            command.arg("-F").arg(config);
        }
        if let Some(port) = robot.ssh_port {
            command.arg(port_flag).arg(port.to_string());
        }
        if let Some(directory) = &self.control_dir {
            command
                .arg("-o")
                .arg(format!("ControlPath={}/%C", directory.display()));
        }
        let timeout = self.connect_timeout_s.max(1);
        command.args(["-o", "BatchMode=yes", "-o", &format!("ConnectTimeout={timeout}")]);
    }

    /// Open the shared connection to `robot` (`ssh -M -N -f`, in the background until
    /// [`SshOptions::close_master`]); without a `control_dir` nothing. Its stderr goes to a file beside
    /// the socket rather than a pipe: the backgrounded master would hold a pipe open.
    pub fn open_master(&self, robot: &RobotEntry) -> Result<(), RemoteError> {
        let Some(directory) = &self.control_dir else {
            return Ok(());
        };
        let log_path = directory.join(format!("{}.ssh-master.log", robot.name));
        let log = std::fs::File::create(&log_path).map_err(|error| RemoteError::Spawn {
            program: "ssh".to_owned(),
            error: format!("{}: {error}", log_path.display()),
        })?;
        let mut command = Command::new("ssh");
        self.common(&mut command, "-p", robot);
        command
            .args([
                "-o",
                "ControlMaster=yes",
                "-o",
                "ControlPersist=120",
                "-M",
                "-N",
                "-f",
            ])
            .arg(&robot.ssh_destination)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(log);
        let status = command.status().map_err(|error| RemoteError::Spawn {
            program: "ssh".to_owned(),
            error: error.to_string(),
        })?;
        if status.success() {
            return Ok(());
        }
        let stderr = std::fs::read_to_string(&log_path).unwrap_or_default();
        Err(RemoteError::Failed {
            program: "ssh".to_owned(),
            status: status.code().unwrap_or(-1),
            stderr: stderr
                .trim()
                .lines()
                .last()
                .unwrap_or("(nothing on stderr)")
                .to_owned(),
        })
    }

    /// Close the shared connection to `robot`, if one is open.
    pub fn close_master(&self, robot: &RobotEntry) {
        if self.control_dir.is_none() {
            return;
        }
        let mut command = Command::new("ssh");
        self.common(&mut command, "-p", robot);
        command
            .args(["-O", "exit"])
            .arg(&robot.ssh_destination)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null());
        let _ = command.status();
    }

    /// `ssh ROBOT -- SCRIPT`: the script runs in the robot user's login shell (POSIX sh syntax).
    pub fn ssh(&self, robot: &RobotEntry, script: &str) -> Command {
        let mut command = Command::new("ssh");
        self.common(&mut command, "-p", robot);
        command
            .arg(&robot.ssh_destination)
            .arg("--")
            .arg(script)
            .stdin(Stdio::null());
        command
    }

    /// `scp -q LOCAL ROBOT:REMOTE`.
    pub fn copy_to(&self, robot: &RobotEntry, local: &Path, remote: &str) -> Command {
        let mut command = Command::new("scp");
        self.common(&mut command, "-P", robot);
        command
            .arg("-q")
            .arg(local)
            .arg(format!("{}:{remote}", robot.ssh_destination))
            .stdin(Stdio::null());
        command
    }

    /// `scp -q -r ROBOT:REMOTE LOCAL` (a directory and what it holds).
    pub fn copy_from(&self, robot: &RobotEntry, remote: &str, local: &Path) -> Command {
        let mut command = Command::new("scp");
        self.common(&mut command, "-P", robot);
        command
            .arg("-q")
            .arg("-r")
            .arg(format!("{}:{remote}", robot.ssh_destination))
            .arg(local)
            .stdin(Stdio::null());
        command
    }
}

/// Run `command`, returning its stdout; a failure keeps the last lines of its stderr for the operator.
pub fn run(mut command: Command) -> Result<String, RemoteError> {
    let program = command.get_program().to_string_lossy().into_owned();
    let output = command
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .output()
        .map_err(|error| RemoteError::Spawn {
            program: program.clone(),
            error: error.to_string(),
        })?;
    if output.status.success() {
        return Ok(String::from_utf8_lossy(&output.stdout).into_owned());
    }
    let stderr = String::from_utf8_lossy(&output.stderr);
    let lines: Vec<&str> = stderr
        .lines()
        .map(str::trim)
        .filter(|line| !line.is_empty())
        .collect();
    let tail = lines[lines.len().saturating_sub(3)..].join("; ");
    Err(RemoteError::Failed {
        program,
        status: output.status.code().unwrap_or(-1),
        stderr: if tail.is_empty() {
            "(nothing on stderr)".to_owned()
        } else {
            tail
        },
    })
}

/// The command line a person would type, for `--dry-run`: arguments with spaces or quotes are quoted.
pub fn describe(command: &Command) -> String {
    std::iter::once(command.get_program().to_owned())
        .chain(command.get_args().map(OsString::from))
        .map(|argument| quote(&argument.to_string_lossy()))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Single-quote `text` for a POSIX shell when it needs it.
pub fn quote(text: &str) -> String {
    let plain = !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "._-/=:@,+%".contains(c));
    if plain {
        text.to_owned()
    } else {
        format!("'{}'", text.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fleet::Inventory;

    #[test]
    fn commands_carry_the_port_config_and_batch_mode() {
        let inventory = Inventory::parse(
            "[[robot]]\nname = \"a\"\nhost = \"127.0.0.1\"\nssh_port = 2222\n",
            Path::new("robots.toml"),
        )
        .unwrap();
        let options = SshOptions {
            config: Some(PathBuf::from("/t/ssh config")),
            connect_timeout_s: 5,
            control_dir: None,
        };
        let robot = &inventory.robots[0];
        let ssh = describe(&options.ssh(robot, "echo 'hi'"));
        assert_eq!(
            ssh,
            "ssh -F '/t/ssh config' -p 2222 -o BatchMode=yes -o ConnectTimeout=5 nao@127.0.0.1 -- 'echo '\\''hi'\\'''"
        );
        let scp = describe(&options.copy_to(robot, Path::new("/b/agent"), "/home/nao/x"));
        assert!(scp.starts_with("scp -F '/t/ssh config' -P 2222 "), "{scp}");
        assert!(scp.ends_with("-q /b/agent nao@127.0.0.1:/home/nao/x"), "{scp}");
    }
}
