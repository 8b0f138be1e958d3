//! The station's side of the QUIC link: latest sensor frame and link statistics, never blocking.
//!
//! The link itself lives in the `link` crate ([`LinkClient`] is its synchronous handle, with its own small
//! runtime). This module adds what the station needs around it: the station's `Hello`, and connecting to
//! a paired robot with the stored keys. The link is told that the heartbeats come from the caller: the
//! session's control loop sends the core's, so the agent's watchdog hears the control loop itself.

use std::net::SocketAddr;
use std::path::{Path, PathBuf};

use link::{ClientSettings, HeartbeatSource, Identity, LinkError, Role, TrustStore};

pub use link::{BlockingStationLink as LinkClient, ControlState, LinkState, LinkStatistics};

/// Why a link could not be set up.
#[derive(Debug, thiserror::Error)]
pub enum LinkClientError {
    /// Keys, trust list or transport.
    #[error(transparent)]
    Link(#[from] LinkError),
    /// No configuration directory could be found.
    #[error("no home directory, so no configuration directory: pass --config-dir")]
    NoConfigDirectory,
}

pub use session::hello::station_hello;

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
    Ok(LinkClient::start(station_settings(address, identity, trust))?)
}

/// The link settings of an operator's station: its `Hello`, and heartbeats from the control loop (the
/// session driver sends the core's), never from the link's own task.
pub fn station_settings(address: SocketAddr, identity: Identity, trust: TrustStore) -> ClientSettings {
    let mut settings = ClientSettings::new(address, identity, trust, station_hello());
    settings.heartbeats = HeartbeatSource::Caller;
    settings
}
