//! The agent's side of the link: a QUIC server that admits only pinned stations. What the agent does with
//! a connection (handshake, commands, datagrams) is the agent's business; this is only the transport.
//!
//! Handshakes never wait for each other: each incoming connection completes (or times out) in a task of
//! its own, within [`HandshakeLimits`]: a bounded number in progress, per source address and in total, and
//! past a load threshold a QUIC Retry that makes a client prove its address before the server keeps any
//! state. An unanswered Initial therefore costs one slot for at most [`HandshakeLimits::timeout`], and a
//! flood of them cannot keep a paired station out.

use std::collections::HashMap;
use std::net::{IpAddr, SocketAddr};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use tokio::sync::mpsc;

use protocol::{AgentMessage, StationMessage};

use crate::channel::{MessageReader, MessageWriter};
use crate::counters::DropCounters;
use crate::error::LinkError;
use crate::fingerprint::Fingerprint;
use crate::identity::Identity;
use crate::transport;
use crate::trust::TrustStore;

/// Bounds on handshakes in progress.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HandshakeLimits {
    /// Handshakes in progress at most; beyond, new Initials are ignored.
    pub total: usize,
    /// Handshakes in progress from one IP address at most.
    pub per_address: usize,
    /// From this many in progress on, a client whose address is not yet validated gets a QUIC Retry.
    pub retry_above: usize,
    /// A handshake that has not finished after this long is dropped.
    pub timeout: Duration,
}

impl Default for HandshakeLimits {
    fn default() -> Self {
        HandshakeLimits {
            total: 64,
            per_address: 8,
            retry_above: 4,
            timeout: Duration::from_secs(1),
        }
    }
}

/// Finished handshakes, in the order they finished.
type Finished = Result<AgentConnection, LinkError>;

/// A listening agent endpoint. Clones share the endpoint (one to accept on, one to close it with).
#[derive(Debug, Clone)]
pub struct AgentListener {
    endpoint: quinn::Endpoint,
    counters: Arc<DropCounters>,
    finished: Arc<tokio::sync::Mutex<mpsc::Receiver<Finished>>>,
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
    /// Listen on `address` (must be called within a tokio runtime) with the default limits.
    pub fn bind(address: SocketAddr, identity: &Identity, trust: TrustStore) -> Result<Self, LinkError> {
        AgentListener::bind_with(address, identity, trust, HandshakeLimits::default())
    }

    /// Listen on `address` with `limits` on the handshakes in progress.
    pub fn bind_with(
        address: SocketAddr,
        identity: &Identity,
        trust: TrustStore,
        limits: HandshakeLimits,
    ) -> Result<Self, LinkError> {
        let counters = Arc::new(DropCounters::default());
        let endpoint = transport::server_endpoint(address, identity, trust.clone(), &counters)?;
        let (sender, finished) = mpsc::channel(16);
        tokio::spawn(admit(endpoint.clone(), sender, limits, trust));
        Ok(AgentListener {
            endpoint,
            counters,
            finished: Arc::new(tokio::sync::Mutex::new(finished)),
        })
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

    /// The next finished handshake: `None` once the listener is closed, `Some(Err)` for a refused, failed
    /// or timed-out one (already counted if the peer was not pinned).
    pub async fn accept(&self) -> Option<Result<AgentConnection, LinkError>> {
        self.finished.lock().await.recv().await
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

/// Handshakes in progress, per address and in total; a slot is released when its guard drops.
#[derive(Debug, Default)]
struct InProgress {
    by_address: HashMap<IpAddr, usize>,
    total: usize,
}

struct Slot {
    in_progress: Arc<Mutex<InProgress>>,
    address: IpAddr,
}

impl Drop for Slot {
    fn drop(&mut self) {
        let mut in_progress = self
            .in_progress
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        in_progress.total = in_progress.total.saturating_sub(1);
        if let Some(count) = in_progress.by_address.get_mut(&self.address) {
            *count = count.saturating_sub(1);
            if *count == 0 {
                in_progress.by_address.remove(&self.address);
            }
        }
    }
}

/// What to do with a new Initial, given the handshakes in progress.
fn admission(
    in_progress: &Mutex<InProgress>,
    limits: &HandshakeLimits,
    incoming: &quinn::Incoming,
) -> Admission {
    let mut state = in_progress
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let address = incoming.remote_address().ip();
    let from_address = state.by_address.get(&address).copied().unwrap_or(0);
    if state.total >= limits.total || from_address >= limits.per_address {
        return Admission::Ignore;
    }
    if state.total >= limits.retry_above && !incoming.remote_address_validated() && incoming.may_retry() {
        return Admission::Retry;
    }
    state.total += 1;
    *state.by_address.entry(address).or_insert(0) += 1;
    Admission::Handshake
}

enum Admission {
    Handshake,
    Retry,
    Ignore,
}

/// Take every incoming connection at once and finish its handshake in a task of its own.
async fn admit(
    endpoint: quinn::Endpoint,
    finished: mpsc::Sender<Finished>,
    limits: HandshakeLimits,
    trust: TrustStore,
) {
    let in_progress = Arc::new(Mutex::new(InProgress::default()));
    while let Some(incoming) = endpoint.accept().await {
        match admission(&in_progress, &limits, &incoming) {
            Admission::Ignore => {
                incoming.ignore();
                continue;
            }
            Admission::Retry => {
                // Stateless: a client that does not come back with the token costs nothing more.
                let _ = incoming.retry();
                continue;
            }
            Admission::Handshake => {}
        }
        let address = incoming.remote_address();
        let slot = Slot {
            in_progress: Arc::clone(&in_progress),
            address: address.ip(),
        };
        let finished = finished.clone();
        let trust = trust.clone();
        tokio::spawn(async move {
            let _slot = slot;
            let result = match tokio::time::timeout(limits.timeout, incoming).await {
                Ok(Ok(connection)) => {
                    let peer = peer_fingerprint(&connection);
                    // Revoking the station closes its connection at once, whoever holds it.
                    if let Some(peer) = peer {
                        tokio::spawn(trust.close_when_revoked(connection.clone(), peer));
                    }
                    Ok(AgentConnection { connection, peer })
                }
                Ok(Err(error)) => Err(LinkError::Connect {
                    address,
                    reason: error.to_string(),
                }),
                Err(_) => Err(LinkError::Connect {
                    address,
                    reason: format!(
                        "the handshake did not finish within {} ms",
                        limits.timeout.as_millis()
                    ),
                }),
            };
            let _ = finished.send(result).await;
        });
    }
}
