//! The station's side of the QUIC link: latest sensor frame and link statistics, never blocking.
//!
//! The link itself lives in the `link` crate ([`LinkClient`] is its synchronous handle, with its own small
//! runtime). This module adds what the station needs around it: the station's `Hello`, connecting to a
//! paired robot with the stored keys, and the in-process loopback, which starts an agent on a body in this
//! process and connects to it over QUIC on 127.0.0.1 with automatic pairing (the default without
//! `--robot`).

use std::net::SocketAddr;
use std::path::{Path, PathBuf};

use agent::body::Body;
use agent::server::{AgentError, AgentSettings, RunningAgent};
use link::{ClientSettings, Identity, LinkError, Role, TrustStore};
use protocol::{Hello, PROTOCOL_VERSION, schema_hash};
use robot::executor::ExecutorConfig;

pub use link::{BlockingStationLink as LinkClient, ControlState, LinkState, LinkStatistics};

/// Why a link could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum LinkClientError {
    /// Keys, trust list or transport.
    #[error(transparent)]
    Link(#[from] LinkError),
    /// The in-process agent did not start.
    #[error("in-process agent: {0}")]
    Agent(#[from] AgentError),
    /// No configuration directory could be found.
    #[error("no home directory, so no configuration directory: pass --config-dir")]
    NoConfigDirectory,
}

/// The station's `Hello`.
pub fn station_hello() -> Hello {
    Hello {
        protocol_version: PROTOCOL_VERSION,
        schema_hash: schema_hash(),
        software: format!("station {}", env!("CARGO_PKG_VERSION")),
    }
}

/// The station's configuration directory (`~/.config/nao-station` on Linux).
pub fn default_config_dir() -> Result<PathBuf, LinkClientError> {
    directories::ProjectDirs::from("", "", "nao-station")
        .map(|directories| directories.config_dir().to_owned())
        .ok_or(LinkClientError::NoConfigDirectory)
}

/// Connect to the agent at `address` with the keys and pinned agents stored in `config_dir`.
pub fn connect(address: SocketAddr, config_dir: &Path) -> Result<LinkClient, LinkClientError> {
    let identity = Identity::load_or_generate(config_dir, Role::Station)?;
    let trust = TrustStore::load(config_dir, Role::Agent)?;
    Ok(LinkClient::start(ClientSettings::new(
        address,
        identity,
        trust,
        station_hello(),
    ))?)
}

/// An in-process agent and the station's link to it. Dropping it stops both.
pub struct Loopback {
    /// The station's link (declared first so it closes before the agent stops).
    pub link: LinkClient,
    /// The agent.
    pub agent: RunningAgent,
}

impl std::fmt::Debug for Loopback {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter
            .debug_struct("Loopback")
            .field("agent", &self.agent)
            .finish()
    }
}

/// Start an agent on `body` in this process and connect to it over QUIC on 127.0.0.1. Both sides get
/// fresh keys that are never stored, and pin each other.
pub fn start_loopback(body: Box<dyn Body>, executor: ExecutorConfig) -> Result<Loopback, LinkClientError> {
    let agent_identity = Identity::generate(Role::Agent)?;
    let station_identity = Identity::generate(Role::Station)?;
    let settings = AgentSettings {
        listen: SocketAddr::from(([127, 0, 0, 1], 0)),
        identity: agent_identity.clone(),
        trust: TrustStore::with([station_identity.fingerprint()]),
        executor,
    };
    let agent = RunningAgent::start(body, settings)?;
    let trust = TrustStore::with([agent_identity.fingerprint()]);
    let link = LinkClient::start(ClientSettings::new(
        agent.local_addr(),
        station_identity,
        trust,
        station_hello(),
    ))?;
    Ok(Loopback { link, agent })
}

#[cfg(test)]
mod tests {
    use std::time::{Duration, Instant};

    use agent::body::stand_in::StandInBody;
    use protocol::{ArmState, Command, Reply};

    use super::*;

    #[test]
    fn the_loopback_pairs_itself_and_streams_frames() {
        let loopback =
            start_loopback(Box::new(StandInBody::new()), ExecutorConfig::default()).expect("loopback");
        assert_eq!(
            loopback.link.wait_for_handshake(Duration::from_secs(5)),
            ControlState::Allowed
        );
        assert!(matches!(
            loopback.link.command(Command::Arm).expect("reply"),
            Reply::Ack { .. }
        ));
        let deadline = Instant::now() + Duration::from_secs(2);
        while Instant::now() < deadline
            && !loopback
                .link
                .latest_frame()
                .is_some_and(|frame| frame.agent.arm == ArmState::Armed)
        {
            std::thread::sleep(Duration::from_millis(10));
        }
        assert_eq!(
            loopback.link.latest_frame().map(|frame| frame.agent.arm),
            Some(ArmState::Armed)
        );
        assert_eq!(loopback.link.statistics().health.state, LinkState::Up);
    }
}
