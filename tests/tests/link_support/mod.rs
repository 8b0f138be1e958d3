//! Shared helpers for the link and agent integration tests: paired key directories, an `agent` process
//! whose listening address is read from its log line, and a station link to it.
#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::net::SocketAddr;
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use link::{BlockingStationLink, ClientSettings, Fingerprint, Identity, Role, TrustStore};
use protocol::{Hello, PROTOCOL_VERSION, schema_hash};

/// A fresh, empty directory under the system temp dir.
pub fn scratch_directory(name: &str) -> PathBuf {
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|time| time.subsec_nanos())
        .unwrap_or(0);
    let directory = std::env::temp_dir().join(format!("nao-{name}-{}-{nanos}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(&directory).expect("scratch directory");
    directory
}

/// An agent config directory that trusts `station`, with the agent's identity already generated.
pub struct Paired {
    pub agent_directory: PathBuf,
    pub station: Identity,
    pub agent: Fingerprint,
}

pub fn paired(name: &str) -> Paired {
    let agent_directory = scratch_directory(name);
    let agent = Identity::load_or_generate(&agent_directory, Role::Agent).expect("agent identity");
    let station = Identity::generate(Role::Station).expect("station identity");
    TrustStore::with([station.fingerprint()])
        .save(&agent_directory, Role::Station)
        .expect("trust");
    Paired {
        agent_directory,
        station,
        agent: agent.fingerprint(),
    }
}

/// The station's own `Hello`.
pub fn station_hello() -> Hello {
    Hello {
        protocol_version: PROTOCOL_VERSION,
        schema_hash: schema_hash(),
        software: "test station".into(),
    }
}

/// A running `agent` process, killed when dropped.
pub struct AgentProcess {
    pub child: Child,
    pub address: SocketAddr,
    pub log: mpsc::Receiver<String>,
}

impl Drop for AgentProcess {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Start `agent` with `arguments` plus `--listen 127.0.0.1:0 --config-dir DIR`, and wait for its address.
pub fn spawn_agent(arguments: &[&str], config_directory: &std::path::Path) -> AgentProcess {
    try_spawn_agent(arguments, config_directory).expect("the agent starts and reports its address")
}

/// [`spawn_agent`], returning the failure instead of failing the test.
pub fn try_spawn_agent(
    arguments: &[&str],
    config_directory: &std::path::Path,
) -> Result<AgentProcess, String> {
    let binary = tests::binary("agent").expect("agent binary");
    let mut child = Command::new(binary)
        .args(arguments)
        .args(["--listen", "127.0.0.1:0", "--config-dir"])
        .arg(config_directory)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("agent starts");
    let stderr = child.stderr.take().expect("stderr");
    let (sender, log) = mpsc::channel();
    std::thread::spawn(move || {
        for line in BufReader::new(stderr).lines().map_while(Result::ok) {
            if sender.send(line).is_err() {
                break;
            }
        }
    });
    let deadline = Instant::now() + Duration::from_secs(10);
    while Instant::now() < deadline {
        let Ok(line) = log.recv_timeout(Duration::from_millis(100)) else {
            continue;
        };
        if let Some(rest) = line.split("listening on ").nth(1) {
            let address = rest
                .split_whitespace()
                .next()
                .expect("address")
                .parse()
                .expect("socket address");
            return Ok(AgentProcess { child, address, log });
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    Err("the agent did not report its address within 10 s".to_owned())
}

/// A station link to `address` with `station`'s identity, trusting `agent`.
pub fn connect(
    address: SocketAddr,
    station: &Identity,
    agent: Fingerprint,
    observe_only: bool,
) -> BlockingStationLink {
    let mut settings = ClientSettings::new(
        address,
        station.clone(),
        TrustStore::with([agent]),
        station_hello(),
    );
    settings.observe_only = observe_only;
    BlockingStationLink::start(settings).expect("station link")
}

/// Poll `condition` every 5 ms until it holds or `timeout` passes; returns whether it held.
pub fn wait_until(timeout: Duration, mut condition: impl FnMut() -> bool) -> bool {
    let deadline = Instant::now() + timeout;
    loop {
        if condition() {
            return true;
        }
        if Instant::now() >= deadline {
            return false;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}
