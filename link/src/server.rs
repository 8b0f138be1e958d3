//! The agent's side of the link: a QUIC server that admits only pinned stations. What the agent does with
//! a connection (handshake, commands, datagrams) is the agent's business; this is only the transport.

use std::net::SocketAddr;
use std::sync::Arc;

use protocol::{AgentMessage, StationMessage};

use crate::channel::{MessageReader, MessageWriter};
use crate::counters::DropCounters;
use crate::error::LinkError;
use crate::fingerprint::Fingerprint;
use crate::identity::Identity;
use crate::transport;
use crate::trust::TrustStore;

/// A listening agent endpoint. Clones share the endpoint (one to accept on, one to close it with).
#[derive(Debug, Clone)]
pub struct AgentListener {
    endpoint: quinn::Endpoint,
    counters: Arc<DropCounters>,
}

/// One authenticated station connection.
#[derive(Debug, Clone)]
pub struct AgentConnection {
    /// The QUIC connection (datagrams are sent and read on it directly).
    pub connection: quinn::Connection,
    /// The station's pinned fingerprint.
    pub peer: Option<Fingerprint>,
}

impl AgentListener {
    /// Listen on `address` (must be called within a tokio runtime).
    pub fn bind(address: SocketAddr, identity: &Identity, trust: TrustStore) -> Result<Self, LinkError> {
        let counters = Arc::new(DropCounters::default());
        let endpoint = transport::server_endpoint(address, identity, trust, &counters)?;
        Ok(AgentListener { endpoint, counters })
    }

    /// The address actually bound (useful with port 0).
    pub fn local_addr(&self) -> Result<SocketAddr, LinkError> {
        self.endpoint
            .local_addr()
            .map_err(|error| LinkError::Connection(format!("local address: {error}")))
    }

    /// The drop counters of this listener's connections (unauthenticated peers included).
    pub fn counters(&self) -> Arc<DropCounters> {
        Arc::clone(&self.counters)
    }

    /// The next connection attempt: `None` once the listener is closed, `Some(Err)` for a refused or
    /// failed handshake (already counted if the peer was not pinned).
    pub async fn accept(&self) -> Option<Result<AgentConnection, LinkError>> {
        let incoming = self.endpoint.accept().await?;
        let remote = incoming.remote_address();
        Some(match incoming.await {
            Ok(connection) => {
                let peer = peer_fingerprint(&connection);
                Ok(AgentConnection { connection, peer })
            }
            Err(error) => Err(LinkError::Connect {
                address: remote,
                reason: error.to_string(),
            }),
        })
    }

    /// Stop listening and close every connection.
    pub fn close(&self) {
        self.endpoint.close(0u32.into(), b"agent stopping");
    }
}

impl AgentConnection {
    /// Wait for the station to open the command stream.
    pub async fn accept_stream(
        &self,
        counters: Arc<DropCounters>,
    ) -> Result<(MessageWriter<AgentMessage>, MessageReader<StationMessage>), LinkError> {
        let (send, receive) = self
            .connection
            .accept_bi()
            .await
            .map_err(|error| LinkError::Connection(format!("accepting the command stream: {error}")))?;
        Ok((MessageWriter::new(send), MessageReader::new(receive, counters)))
    }
}

/// The fingerprint of the certificate a peer presented.
pub fn peer_fingerprint(connection: &quinn::Connection) -> Option<Fingerprint> {
    let identity = connection.peer_identity()?;
    let certificates = identity
        .downcast::<Vec<rustls::pki_types::CertificateDer<'static>>>()
        .ok()?;
    certificates
        .first()
        .map(|certificate| Fingerprint::of_certificate(certificate))
}
