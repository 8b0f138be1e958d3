//! The link's one error type. Messages name the file, address, fingerprint or message involved; none of
//! them ever contains key material.

use std::net::SocketAddr;
use std::path::PathBuf;

use protocol::wire::WireError;

/// Everything that can go wrong on the link.
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// A key, certificate or trust file could not be read or written.
    #[error("{operation} {}: {source}", path.display())]
    File {
        /// What was being done.
        operation: &'static str,
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A key or certificate file holds something unusable.
    #[error("{}: {reason}", path.display())]
    BadKeyFile {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// A key, certificate or trust file (or its directory) is not safe to use: a symbolic link, not a
    /// regular file, too large, or open to other users.
    #[error("{}", .problem.describe(.path))]
    UnsafeFile {
        /// The file or directory.
        path: PathBuf,
        /// What is wrong with it.
        problem: crate::files::FileProblem,
    },
    /// A fingerprint was not 64 hex digits.
    #[error("fingerprint {text:?} is not 64 hexadecimal digits")]
    BadFingerprint {
        /// The text given (a fingerprint is public, so it may be shown).
        text: String,
    },
    /// Generating a key pair failed.
    #[error("generating the link key pair: {0}")]
    KeyGeneration(String),
    /// TLS or QUIC configuration was refused.
    #[error("link configuration: {0}")]
    Configuration(String),
    /// Binding the UDP socket failed.
    #[error("binding {address}: {source}")]
    Bind {
        /// The address.
        address: SocketAddr,
        /// The cause.
        source: std::io::Error,
    },
    /// Connecting failed (refused, unauthenticated, timed out).
    #[error("connecting to {address}: {reason}")]
    Connect {
        /// The agent's address.
        address: SocketAddr,
        /// Why.
        reason: String,
    },
    /// The connection ended or broke.
    #[error("connection: {0}")]
    Connection(String),
    /// A message could not be encoded.
    #[error("encoding: {0}")]
    Wire(#[from] WireError),
    /// The peers disagree on version or schema, so control is refused on this side too.
    #[error("control refused: {reason}")]
    ControlRefused {
        /// The mismatch, as the handshake described it.
        reason: String,
    },
    /// Another station controls the robot: this one is read-only.
    #[error("{}", protocol::NackReason::NotInControl { holder: holder.clone() })]
    NotInControl {
        /// The fingerprint (hex) of the station in control, if any.
        holder: Option<String>,
    },
    /// No connection to the agent right now.
    #[error("not connected to the agent")]
    NotConnected,
    /// A command was not answered in time.
    #[error("command {id} not answered within {timeout_ms} ms")]
    Timeout {
        /// The command identifier.
        id: u64,
        /// The deadline.
        timeout_ms: u64,
    },
    /// No heartbeat echo has given the robot's clock yet, so a command's expiry cannot be set.
    #[error(
        "no heartbeat echo from the agent within {waited_ms} ms, so the command's expiry on the robot clock is unknown; not sent"
    )]
    RobotClockUnknown {
        /// How long the station waited for an echo.
        waited_ms: u64,
    },
    /// The handshake did not complete.
    #[error("handshake: {0}")]
    Handshake(String),
}
