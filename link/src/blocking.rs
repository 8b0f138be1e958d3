//! A station link for synchronous callers (the terminal UI's thread, batch tools, tests): it owns a small
//! tokio runtime and offers the same operations without `async`.

use std::time::{Duration, Instant};

use protocol::{Command, Reply, SensorFrame, StationDatagram};

use crate::client::{ClientSettings, ControlState, LinkStatistics, StationLink};
use crate::error::LinkError;

/// [`StationLink`] with its own runtime.
pub struct BlockingStationLink {
    link: Option<StationLink>,
    runtime: Option<tokio::runtime::Runtime>,
}

impl std::fmt::Debug for BlockingStationLink {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter
            .debug_struct("BlockingStationLink")
            .field("link", &self.link)
            .finish()
    }
}

impl BlockingStationLink {
    /// Start connecting; returns at once.
    pub fn start(settings: ClientSettings) -> Result<Self, LinkError> {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(1)
            .thread_name("station-link")
            .enable_all()
            .build()
            .map_err(|error| LinkError::Configuration(format!("station link runtime: {error}")))?;
        let link = StationLink::start(settings, runtime.handle())?;
        Ok(BlockingStationLink {
            link: Some(link),
            runtime: Some(runtime),
        })
    }

    fn link(&self) -> Result<&StationLink, LinkError> {
        self.link.as_ref().ok_or(LinkError::NotConnected)
    }

    /// The async link, for callers that have a runtime after all.
    pub fn inner(&self) -> Option<&StationLink> {
        self.link.as_ref()
    }

    /// Wait up to `timeout` for the handshake to finish (agreed or not). Returns the control state.
    pub fn wait_for_handshake(&self, timeout: Duration) -> ControlState {
        let deadline = Instant::now() + timeout;
        loop {
            let control = self.control();
            if control != ControlState::NotConnected || Instant::now() >= deadline {
                return control;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    /// See [`StationLink::control`].
    pub fn control(&self) -> ControlState {
        self.link().map(StationLink::control).unwrap_or_default()
    }

    /// See [`StationLink::latest_frame`].
    pub fn latest_frame(&self) -> Option<SensorFrame> {
        self.link().ok().and_then(StationLink::latest_frame)
    }

    /// See [`StationLink::statistics`].
    pub fn statistics(&self) -> LinkStatistics {
        self.link().map(StationLink::statistics).unwrap_or_default()
    }

    /// Send a command and block until its reply.
    pub fn command(&self, command: Command) -> Result<Reply, LinkError> {
        let link = self.link()?;
        let runtime = self.runtime.as_ref().ok_or(LinkError::NotConnected)?;
        runtime.block_on(link.command(command))
    }

    /// See [`StationLink::agent_software`].
    pub fn agent_software(&self) -> Option<String> {
        self.link().ok().and_then(StationLink::agent_software)
    }

    /// See [`StationLink::robot`].
    pub fn robot(&self) -> Option<protocol::RobotIdentity> {
        self.link().ok().and_then(|link| link.robot())
    }

    /// See [`StationLink::send_datagram`].
    pub fn send_datagram(&self, datagram: &StationDatagram) -> Result<(), LinkError> {
        self.link()?.send_datagram(datagram)
    }
}

impl Drop for BlockingStationLink {
    fn drop(&mut self) {
        if let Some(link) = self.link.take() {
            link.shutdown();
            // Blocking inside another runtime would panic; there the close simply goes out late.
            if let Some(runtime) = &self.runtime
                && tokio::runtime::Handle::try_current().is_err()
            {
                runtime.block_on(link.wait_closed(Duration::from_millis(100)));
            }
            drop(link);
        }
        if let Some(runtime) = self.runtime.take() {
            runtime.shutdown_timeout(Duration::from_millis(200));
        }
    }
}
