//! Connecting a live session: to a real agent at `--robot`, or to an in-process agent on the simulator
//! body over QUIC on 127.0.0.1 — the same path, so everything the operator does works without a robot.

use std::net::{SocketAddr, ToSocketAddrs};
use std::path::PathBuf;

use agent::server::{AgentSettings, RunningAgent};
use link::BlockingStationLink;
use link::ClientSettings;
use link::TrustStore;
use link::{Identity, Role};

use crate::lockstep::station_hello;
use crate::ui::snapshot::RobotKind;

/// Errors while connecting, naming what failed.
pub type ConnectError = Box<dyn std::error::Error + Send + Sync>;

/// A live link, and the in-process agent behind it when there is no robot.
pub struct LiveConnection {
    /// The link.
    pub link: BlockingStationLink,
    /// Simulator or real robot.
    pub kind: RobotKind,
    /// The in-process agent of a loopback session; dropping it stops the agent.
    pub loopback_agent: Option<RunningAgent>,
    /// Where the agent is.
    pub address: SocketAddr,
}

/// The station's configuration directory (keys, pinned agents, key bindings).
pub fn config_dir() -> Result<PathBuf, ConnectError> {
    directories::ProjectDirs::from("", "", "nao-station")
        .map(|dirs| dirs.config_dir().to_owned())
        .ok_or_else(|| "no home directory: cannot find the configuration directory".into())
}

/// Parse `HOST[:PORT]` and resolve it.
pub fn resolve(robot: &str) -> Result<SocketAddr, ConnectError> {
    let with_port = if robot
        .rsplit_once(':')
        .is_some_and(|(_, port)| port.parse::<u16>().is_ok())
    {
        robot.to_owned()
    } else {
        format!("{robot}:{}", link::DEFAULT_PORT)
    };
    with_port
        .to_socket_addrs()
        .map_err(|error| format!("--robot {robot:?}: {error}"))?
        .next()
        .ok_or_else(|| format!("--robot {robot:?}: no address").into())
}

/// Connect to the agent at `robot` with this station's stored key and pinned agents (`station pair`).
pub fn connect_robot(robot: &str) -> Result<LiveConnection, ConnectError> {
    let address = resolve(robot)?;
    let directory = config_dir()?;
    let identity = Identity::load_or_generate(&directory, Role::Station)?;
    let trust = TrustStore::load(&directory, Role::Agent)?;
    let link = BlockingStationLink::start(ClientSettings::new(address, identity, trust, station_hello()))?;
    Ok(LiveConnection {
        link,
        kind: RobotKind::Real,
        loopback_agent: None,
        address,
    })
}

/// Start an agent on `body` in this process and connect to it over QUIC on 127.0.0.1. Both sides get
/// fresh keys and pin each other, so the loopback pairs itself without touching the stored keys.
pub fn connect_loopback(body: Box<dyn agent::body::Body>) -> Result<LiveConnection, ConnectError> {
    let agent_identity = Identity::generate(Role::Agent)?;
    let station_identity = Identity::generate(Role::Station)?;
    let settings = AgentSettings {
        listen: SocketAddr::from(([127, 0, 0, 1], 0)),
        trust: TrustStore::with([station_identity.fingerprint()]),
        identity: agent_identity.clone(),
        executor: Default::default(),
    };
    let agent = RunningAgent::start(body, settings)?;
    let address = agent.local_addr();
    let trust = TrustStore::with([agent_identity.fingerprint()]);
    let link = BlockingStationLink::start(ClientSettings::new(
        address,
        station_identity,
        trust,
        station_hello(),
    ))?;
    Ok(LiveConnection {
        link,
        kind: RobotKind::Simulator,
        loopback_agent: Some(agent),
        address,
    })
}
