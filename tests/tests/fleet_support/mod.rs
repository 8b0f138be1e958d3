//! Robots made of an OpenSSH server: each [`SshRobot`] is Debian's `sshd` on its own port of 127.0.0.1,
//! with a throwaway host key, the current user logging in with a throwaway key, a temporary directory as
//! the robot's home and a `systemctl` stand-in on the session's PATH that starts and stops the agent the
//! unit names (it reads the installed unit's `ExecStart=`). `station deploy` and `station logs fetch`
//! are tested against them exactly as against a NAO.
//!
//! sshd run as root needs its privilege separation directory `/run/sshd`; where it is missing (a CI
//! container) the server is started in a private mount namespace with a directory of the test's own
//! bound over `/run`, so nothing outside the temporary directory is created. If sshd cannot start at
//! all the test fails with its log; it never skips.
#![allow(dead_code)]

use std::io::Write;
use std::net::{TcpListener, TcpStream, UdpSocket};
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const SSHD: &str = "/usr/sbin/sshd";

/// The keys every robot of a test shares: the user's throwaway key and the ssh client's files.
pub struct SshClient {
    pub directory: PathBuf,
    pub user: String,
    pub key: PathBuf,
    pub config: PathBuf,
    pub known_hosts: PathBuf,
}

impl SshClient {
    pub fn new(directory: &Path) -> Self {
        assert!(
            Path::new(SSHD).exists(),
            "{SSHD} is missing: install openssh-server (./x test does)"
        );
        let key = directory.join("user-key");
        keygen(&key);
        let user = String::from_utf8(Command::new("id").arg("-un").output().expect("id -un").stdout)
            .expect("user name")
            .trim()
            .to_owned();
        let config = directory.join("ssh_config");
        let known_hosts = directory.join("known_hosts");
        std::fs::write(&config, "").expect("ssh config");
        std::fs::write(&known_hosts, "").expect("known hosts");
        SshClient {
            directory: directory.to_owned(),
            user,
            key,
            config,
            known_hosts,
        }
    }

    /// Add `robot` to the ssh config as a host alias (its name) and its host key to known_hosts.
    fn add(&self, robot: &SshRobot) {
        let mut config = std::fs::OpenOptions::new()
            .append(true)
            .open(&self.config)
            .expect("ssh config");
        writeln!(
            config,
            "Host {}\n  HostName 127.0.0.1\n  Port {}\n  User {}\n  IdentityFile {}\n  IdentitiesOnly yes\n  \
             UserKnownHostsFile {}\n  StrictHostKeyChecking yes\n  LogLevel ERROR\n",
            robot.name,
            robot.ssh_port,
            self.user,
            self.key.display(),
            self.known_hosts.display()
        )
        .expect("ssh config");
        let public = std::fs::read_to_string(robot.directory.join("host-key.pub")).expect("host key");
        let mut hosts = std::fs::OpenOptions::new()
            .append(true)
            .open(&self.known_hosts)
            .expect("known hosts");
        let mut fields = public.split_whitespace();
        let (kind, body) = (fields.next().expect("type"), fields.next().expect("key"));
        writeln!(hosts, "[127.0.0.1]:{} {kind} {body}", robot.ssh_port).expect("known hosts");
    }
}

fn keygen(path: &Path) {
    let status = Command::new("ssh-keygen")
        .args(["-q", "-t", "ed25519", "-N", "", "-f"])
        .arg(path)
        .stdin(Stdio::null())
        .status()
        .expect("ssh-keygen runs (install openssh-client)");
    assert!(status.success(), "ssh-keygen failed");
}

/// A free TCP port on 127.0.0.1 (for sshd).
pub fn free_tcp_port() -> u16 {
    TcpListener::bind("127.0.0.1:0")
        .and_then(|listener| listener.local_addr())
        .expect("free tcp port")
        .port()
}

/// A free UDP port on 127.0.0.1 (for an agent).
pub fn free_udp_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .and_then(|socket| socket.local_addr())
        .expect("free udp port")
        .port()
}

/// One robot: an sshd, a home, a unit directory and a systemctl stand-in.
pub struct SshRobot {
    pub name: String,
    pub directory: PathBuf,
    pub home: PathBuf,
    pub unit_dir: PathBuf,
    pub state: PathBuf,
    pub ssh_port: u16,
    pub agent_port: u16,
    sshd: Child,
}

impl SshRobot {
    pub fn start(client: &SshClient, name: &str) -> Self {
        let directory = client.directory.join(name);
        let home = directory.join("home");
        let unit_dir = directory.join("systemd");
        let state = directory.join("systemctl-state");
        let bin = directory.join("standin-bin");
        for dir in [&home, &unit_dir, &state, &bin] {
            std::fs::create_dir_all(dir).expect("robot directories");
        }
        keygen(&directory.join("host-key"));
        std::fs::copy(
            client.key.with_extension("pub"),
            directory.join("authorized_keys"),
        )
        .expect("authorized key");
        write_systemctl(&bin.join("systemctl"), &unit_dir, &state);
        let ssh_port = free_tcp_port();
        let agent_port = free_udp_port();
        let config = directory.join("sshd_config");
        std::fs::write(
            &config,
            format!(
                "HostKey {dir}/host-key\nAuthorizedKeysFile {dir}/authorized_keys\nStrictModes no\n\
                 PasswordAuthentication no\nKbdInteractiveAuthentication no\nUsePAM no\n\
                 PermitRootLogin prohibit-password\nListenAddress 127.0.0.1\nPidFile {dir}/sshd.pid\n\
                 Subsystem sftp /usr/lib/openssh/sftp-server\nSetEnv PATH={bin}:/usr/local/bin:/usr/bin:/bin\n",
                dir = directory.display(),
                bin = bin.display()
            ),
        )
        .expect("sshd config");
        let log = std::fs::File::create(directory.join("sshd.log")).expect("sshd log");
        let root = Command::new("id")
            .arg("-u")
            .output()
            .map(|output| String::from_utf8_lossy(&output.stdout).trim() == "0")
            .unwrap_or(false);
        let mut command = if root && !Path::new("/run/sshd").is_dir() {
            // sshd as root chroots its unprivileged child into /run/sshd: give it one in a private
            // mount namespace rather than creating it on the machine.
            let run = directory.join("run");
            std::fs::create_dir_all(run.join("sshd")).expect("privilege separation dir");
            for dir in [run.clone(), run.join("sshd")] {
                std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o755)).expect("chmod");
            }
            let mut command = Command::new("unshare");
            command.arg("--mount").arg("sh").arg("-c").arg(format!(
                "mount --bind {run} /run && exec {SSHD} -D -e -f {config} -p {ssh_port}",
                run = run.display(),
                config = config.display()
            ));
            command
        } else {
            let mut command = Command::new(SSHD);
            command
                .args(["-D", "-e", "-f"])
                .arg(&config)
                .args(["-p", &ssh_port.to_string()]);
            command
        };
        let sshd = command
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(log)
            .spawn()
            .expect("sshd starts");
        let robot = SshRobot {
            name: name.to_owned(),
            directory,
            home,
            unit_dir,
            state,
            ssh_port,
            agent_port,
            sshd,
        };
        let deadline = Instant::now() + Duration::from_secs(10);
        while TcpStream::connect(("127.0.0.1", ssh_port)).is_err() {
            assert!(
                Instant::now() < deadline,
                "sshd for {name} did not listen on port {ssh_port} within 10 s: {}",
                robot.sshd_log()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
        client.add(&robot);
        robot
    }

    pub fn sshd_log(&self) -> String {
        std::fs::read_to_string(self.directory.join("sshd.log")).unwrap_or_default()
    }

    /// The inventory table of this robot.
    pub fn inventory_entry(&self, user: &str) -> String {
        format!(
            "[[robot]]\nname = \"{name}\"\nhost = \"127.0.0.1\"\nssh_host = \"{name}\"\nuser = \"{user}\"\n\
             home = \"{home}\"\nunit_dir = \"{units}\"\nagent_port = {port}\nlisten = \"127.0.0.1\"\n\
             body_args = \"--body stand-in\"\nlog_dir = \"{state}\"\n",
            name = self.name,
            state = self.state.display(),
            home = self.home.display(),
            units = self.unit_dir.display(),
            port = self.agent_port
        )
    }

    /// The PID of the agent the stand-in started, if it runs.
    pub fn agent_pid(&self) -> Option<u32> {
        let pid: u32 = std::fs::read_to_string(self.state.join("nao-agent.service.pid"))
            .ok()?
            .trim()
            .parse()
            .ok()?;
        let stat = std::fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
        (!stat.contains(") Z ")).then_some(pid)
    }

    /// What the stand-in was asked, one call a line.
    pub fn systemctl_log(&self) -> String {
        std::fs::read_to_string(self.state.join("systemctl.log")).unwrap_or_default()
    }

    /// The agent's own log (stderr of the service).
    pub fn agent_log(&self) -> String {
        std::fs::read_to_string(self.state.join("nao-agent.service.log")).unwrap_or_default()
    }
}

impl Drop for SshRobot {
    fn drop(&mut self) {
        if let Some(pid) = self.agent_pid() {
            let _ = Command::new("kill").args(["-KILL", &pid.to_string()]).status();
        }
        let _ = self.sshd.kill();
        let _ = self.sshd.wait();
    }
}

/// The systemctl stand-in: `daemon-reload`, `start`/`stop`/`restart UNIT` (SIGTERM, up to 6 s, then
/// SIGKILL, as the unit's `TimeoutStopSec` would), `show -p MainPID --value UNIT`. It starts the unit's
/// `ExecStart=` command detached, its output in `STATE/UNIT.log`.
fn write_systemctl(path: &Path, unit_dir: &Path, state: &Path) {
    let script = format!(
        r#"#!/bin/sh
# systemctl stand-in for tests/tests/fleet_deploy.rs (not systemd: one process per unit, no dependencies).
units={units}
state={state}
echo "$*" >> "$state/systemctl.log"
alive() {{ [ -r "/proc/$1/stat" ] && ! grep -q ') Z ' "/proc/$1/stat"; }}
stop() {{
  if [ -f "$state/$1.pid" ]; then
    pid=$(cat "$state/$1.pid")
    kill -TERM "$pid" 2>/dev/null || true
    i=0
    while alive "$pid" && [ $i -lt 60 ]; do sleep 0.1; i=$((i+1)); done
    kill -KILL "$pid" 2>/dev/null || true
    rm -f "$state/$1.pid"
  fi
}}
start() {{
  command=$(sed -n 's/^ExecStart=//p' "$units/$1")
  if [ -z "$command" ]; then echo "Unit $1 not found." >&2; exit 5; fi
  setsid $command </dev/null >>"$state/$1.log" 2>&1 &
  echo $! > "$state/$1.pid"
}}
case "$1" in
  daemon-reload) ;;
  stop) stop "$2" ;;
  start) start "$2" ;;
  restart) stop "$2"; start "$2" ;;
  show)
    for unit; do :; done
    pid=0
    if [ -f "$state/$unit.pid" ] && alive "$(cat "$state/$unit.pid")"; then pid=$(cat "$state/$unit.pid"); fi
    echo "$pid" ;;
  *) echo "systemctl stand-in: $1 is not supported" >&2; exit 1 ;;
esac
"#,
        units = unit_dir.display(),
        state = state.display()
    );
    std::fs::write(path, script).expect("systemctl stand-in");
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755)).expect("chmod");
}
