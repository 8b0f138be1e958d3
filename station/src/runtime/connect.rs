//! Connecting a live session: to a real agent at `--robot`, or to an in-process agent on the simulator
//! body over QUIC on 127.0.0.1 — the same path, so everything the operator does works without a robot.
//! The link itself is `crate::link_client`; this only resolves the operator's arguments.

use std::net::{SocketAddr, ToSocketAddrs};

use agent::server::RunningAgent;
use link::BlockingStationLink;

use crate::link_client;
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
    let link = link_client::connect(address, &link_client::default_config_dir()?)?;
    Ok(LiveConnection {
        link,
        kind: RobotKind::Real,
        loopback_agent: None,
    })
}

/// Start an agent on `body` in this process and connect to it; the loopback pairs itself.
pub fn connect_loopback(body: Box<dyn agent::body::Body>) -> Result<LiveConnection, ConnectError> {
    let loopback = link_client::start_loopback(body, Default::default())?;
    Ok(LiveConnection {
        link: loopback.link,
        kind: RobotKind::Simulator,
        loopback_agent: Some(loopback.agent),
    })
}
