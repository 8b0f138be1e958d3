//! Building the QUIC endpoints: TLS 1.3 with the ring provider, both sides presenting their own
//! certificate and verifying the other's against pinned fingerprints, datagrams enabled, and timeouts
//! short enough that a dead peer is noticed within the watchdog's budget.

use std::net::SocketAddr;
use std::sync::Arc;
use std::time::Duration;

use quinn::crypto::rustls::{QuicClientConfig, QuicServerConfig};

use crate::counters::DropCounters;
use crate::error::LinkError;
use crate::identity::Identity;
use crate::trust::TrustStore;
use crate::verifier::PinnedVerifier;

/// The ALPN protocol name both sides require.
pub const ALPN: &[u8] = b"nao-station/1";

/// The server name the station asks for (not checked: pinning replaces names).
pub const SERVER_NAME: &str = "nao-agent";

/// The port the agent listens on by default.
pub const DEFAULT_PORT: u16 = 47_800;

/// A QUIC connection with no traffic at all for this long is closed (heartbeats flow at 10 Hz).
pub const IDLE_TIMEOUT: Duration = Duration::from_secs(3);

fn transport() -> Result<Arc<quinn::TransportConfig>, LinkError> {
    let mut transport = quinn::TransportConfig::default();
    let idle = quinn::IdleTimeout::try_from(IDLE_TIMEOUT)
        .map_err(|error| LinkError::Configuration(format!("idle timeout: {error}")))?;
    transport
        .max_idle_timeout(Some(idle))
        .keep_alive_interval(Some(Duration::from_millis(500)))
        .datagram_receive_buffer_size(Some(256 * 1024))
        .max_concurrent_uni_streams(0u32.into())
        .max_concurrent_bidi_streams(1u32.into());
    Ok(Arc::new(transport))
}

/// The ring crypto provider. rustls 0.23.48 deprecates it for lacking post-quantum key exchange; the
/// workspace chose ring because aws-lc-rs needs cmake and a C toolchain per target, which makes the NAO
/// cross-build fragile. Revisit when the link leaves the lab network.
#[allow(deprecated)]
pub(crate) fn provider() -> Arc<rustls::crypto::CryptoProvider> {
    Arc::new(rustls::crypto::ring::default_provider())
}

/// The agent's server endpoint on `address`.
pub fn server_endpoint(
    address: SocketAddr,
    identity: &Identity,
    trust: TrustStore,
    counters: &DropCounters,
) -> Result<quinn::Endpoint, LinkError> {
    let provider = provider();
    let verifier = PinnedVerifier::new(trust, &provider, counters.unauthenticated_counter());
    let mut tls = rustls::ServerConfig::builder_with_provider(Arc::clone(&provider))
        .with_protocol_versions(&[&rustls::version::TLS13])
        .map_err(|error| LinkError::Configuration(error.to_string()))?
        .with_client_cert_verifier(Arc::new(verifier))
        .with_single_cert(identity.certificate_chain(), identity.private_key())
        .map_err(|error| LinkError::Configuration(format!("agent certificate: {error}")))?;
    tls.alpn_protocols = vec![ALPN.to_vec()];
    let crypto =
        QuicServerConfig::try_from(tls).map_err(|error| LinkError::Configuration(error.to_string()))?;
    let mut config = quinn::ServerConfig::with_crypto(Arc::new(crypto));
    config.transport_config(transport()?);
    quinn::Endpoint::server(config, address).map_err(|source| LinkError::Bind { address, source })
}

/// The station's client configuration.
pub fn client_config(
    identity: &Identity,
    trust: TrustStore,
    counters: &DropCounters,
) -> Result<quinn::ClientConfig, LinkError> {
    let provider = provider();
    let verifier = PinnedVerifier::new(trust, &provider, counters.unauthenticated_counter());
    let mut tls = rustls::ClientConfig::builder_with_provider(Arc::clone(&provider))
        .with_protocol_versions(&[&rustls::version::TLS13])
        .map_err(|error| LinkError::Configuration(error.to_string()))?
        .dangerous()
        .with_custom_certificate_verifier(Arc::new(verifier))
        .with_client_auth_cert(identity.certificate_chain(), identity.private_key())
        .map_err(|error| LinkError::Configuration(format!("station certificate: {error}")))?;
    tls.alpn_protocols = vec![ALPN.to_vec()];
    let crypto =
        QuicClientConfig::try_from(tls).map_err(|error| LinkError::Configuration(error.to_string()))?;
    let mut config = quinn::ClientConfig::new(Arc::new(crypto));
    config.transport_config(transport()?);
    Ok(config)
}

/// A client endpoint on an ephemeral port of the right address family for `agent`.
pub fn client_endpoint(agent: SocketAddr) -> Result<quinn::Endpoint, LinkError> {
    let local: SocketAddr = if agent.is_ipv6() {
        SocketAddr::from((std::net::Ipv6Addr::UNSPECIFIED, 0))
    } else {
        SocketAddr::from((std::net::Ipv4Addr::UNSPECIFIED, 0))
    };
    quinn::Endpoint::client(local).map_err(|source| LinkError::Bind {
        address: local,
        source,
    })
}
