//! The authenticated QUIC link between the station and the robot-side agent (quinn with rustls/ring).
//!
//! Sensor frames, heartbeats and corrections travel as unreliable datagrams where the latest value wins;
//! commands travel on one reliable stream, each answered by an ack or a nack. Both sides pin each other's
//! keys: each generates a key pair and self-signed certificate on first use ([`Identity`]), and accepts
//! only peers whose certificate SHA-256 is in its [`TrustStore`]. This crate is kept apart from `protocol`
//! on purpose: the pure core depends on the vocabulary, and must not pull in a network stack with it. It is
//! *not* a place for decisions or for the watchdog, which belongs to the agent.
//!
//! - Station: [`StationLink::start`] connects, handshakes, heartbeats at 10 Hz, reconnects with backoff,
//!   and keeps the latest frame and [`LinkStatistics`] readable without blocking.
//! - Agent: [`AgentListener::bind`] accepts pinned stations; the agent crate runs the session.

pub mod backoff;
pub mod beacon;
pub mod blocking;
pub mod channel;
pub mod client;
pub mod counters;
pub mod error;
pub mod failure;
pub mod files;
pub mod fingerprint;
pub mod health;
pub mod identity;
pub mod server;
pub mod transport;
pub mod trust;
pub mod verifier;

pub use backoff::Backoff;
pub use beacon::{Beacon, BeaconError, VerifiedBeacon};
pub use blocking::BlockingStationLink;
pub use client::{ClientSettings, ControlState, HeartbeatSource, LinkStatistics, StationLink};
pub use counters::{DropCounters, DropCounts};
pub use error::LinkError;
pub use failure::LinkFailure;
pub use fingerprint::Fingerprint;
pub use health::{HealthSnapshot, LinkHealth, LinkState, RobotClock, RoundTrip};
pub use identity::{Identity, Role};
pub use server::{AgentConnection, AgentListener, HandshakeLimits};
pub use transport::DEFAULT_PORT;
pub use trust::{TrustChange, TrustFile, TrustFileWatch, TrustStore};
