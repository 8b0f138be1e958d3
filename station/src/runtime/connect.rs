//! Connecting a live session: to a real agent at `--robot`, or to the loopback simulator, which runs the
//! simulator and the robot core in this process (the same executor the agent runs on a NAO). To try the
//! network path without a robot, run `agent --body sim` and connect to it with `--robot 127.0.0.1`.
//! The link itself is `crate::link_client`; this only resolves the operator's arguments.

use std::net::{SocketAddr, ToSocketAddrs};
use std::sync::Arc;

use link::BlockingStationLink;
use robot::executor::ExecutorConfig;

use super::live::LiveRobot;
use crate::link_client;
use crate::ui::snapshot::RobotKind;
use session::{Hold, LocalRobot, RemoteRobot};

/// Errors while connecting, naming what failed.
pub type ConnectError = Box<dyn std::error::Error + Send + Sync>;

/// The robot of a live session, and the link to it when it is not in this process.
pub struct LiveConnection {
    /// The robot, for the session driver.
    pub robot: LiveRobot,
    /// The link, when the robot is across it.
    pub link: Option<Arc<BlockingStationLink>>,
    /// Simulator or real robot.
    pub kind: RobotKind,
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
    let link = Arc::new(link_client::connect(
        address,
        &link_client::default_config_dir()?,
    )?);
    Ok(LiveConnection {
        robot: Box::new(RemoteRobot::new(Arc::clone(&link))?),
        link: Some(link),
        kind: RobotKind::Real,
    })
}

/// The loopback simulator: `sim` and the robot core in this process. The simulated robot is held upright
/// until the operator arms, as a NAO just put down is.
pub fn loopback(sim: sim::SimConfig) -> Result<LiveConnection, ConnectError> {
    let robot = LocalRobot::new(sim, ExecutorConfig::default(), Hold::UntilStiff)?;
    Ok(LiveConnection {
        robot: Box::new(robot),
        link: None,
        kind: RobotKind::Simulator,
    })
}
