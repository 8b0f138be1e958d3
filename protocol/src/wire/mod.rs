//! The station↔agent wire encoding: compact, bounded, and never panicking on bad input.
//!
//! Every message is one version byte ([`WIRE_VERSION`]) followed by its postcard encoding. Each message kind
//! has a size bound ([`WireMessage::MAX_SIZE`]) that is checked before any decoding, so an oversized input
//! costs nothing but a counter. Datagrams carry exactly one message; the reliable stream carries messages
//! behind a little-endian `u32` length prefix (see [`framing`]). This module is pure: no sockets, no clock.

pub mod framing;

use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::messages::{AgentDatagram, AgentMessage, StationDatagram, StationMessage};

pub use framing::{FrameDecoder, LENGTH_PREFIX_SIZE, encode_frame};

/// The first byte of every encoded message. Bumped when the byte layout changes, independently of
/// [`crate::PROTOCOL_VERSION`] (which is about meaning and is checked in the handshake).
pub const WIRE_VERSION: u8 = 1;

/// Which of the four message kinds a buffer was meant to hold, for error messages and counters.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MessageKind {
    /// [`StationMessage`] on the reliable stream.
    StationMessage,
    /// [`AgentMessage`] on the reliable stream.
    AgentMessage,
    /// [`StationDatagram`].
    StationDatagram,
    /// [`AgentDatagram`].
    AgentDatagram,
}

impl std::fmt::Display for MessageKind {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = match self {
            MessageKind::StationMessage => "station message",
            MessageKind::AgentMessage => "agent message",
            MessageKind::StationDatagram => "station datagram",
            MessageKind::AgentDatagram => "agent datagram",
        };
        formatter.write_str(name)
    }
}

/// Why bytes could not be encoded or decoded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum WireError {
    /// Nothing to decode.
    #[error("{kind}: empty input")]
    Empty {
        /// The expected kind.
        kind: MessageKind,
    },
    /// The version byte is not [`WIRE_VERSION`].
    #[error("{kind}: wire version {found}, expected {expected}")]
    WrongVersion {
        /// The expected kind.
        kind: MessageKind,
        /// The version byte found.
        found: u8,
        /// [`WIRE_VERSION`].
        expected: u8,
    },
    /// Larger than the kind's bound (checked before decoding, and on encoding).
    #[error("{kind}: {size} bytes exceed the bound of {max} bytes")]
    Oversized {
        /// The kind.
        kind: MessageKind,
        /// Bytes seen or produced.
        size: usize,
        /// The bound.
        max: usize,
    },
    /// The body is not a valid postcard encoding of the kind (truncated, unknown variant, bad varint...).
    #[error("{kind}: malformed body: {reason}")]
    Malformed {
        /// The kind.
        kind: MessageKind,
        /// postcard's explanation.
        reason: String,
    },
    /// A valid message followed by bytes that belong to nothing.
    #[error("{kind}: {count} trailing bytes after the message")]
    TrailingBytes {
        /// The kind.
        kind: MessageKind,
        /// How many.
        count: usize,
    },
    /// Serialisation failed (cannot happen for the message types, but is never unwrapped).
    #[error("{kind}: cannot encode: {reason}")]
    Encode {
        /// The kind.
        kind: MessageKind,
        /// postcard's explanation.
        reason: String,
    },
}

/// A message that can travel on the wire, with its size bound.
pub trait WireMessage: Serialize + DeserializeOwned {
    /// Which kind this is.
    const KIND: MessageKind;
    /// The largest encoding accepted, version byte included.
    const MAX_SIZE: usize;
}

impl WireMessage for StationMessage {
    const KIND: MessageKind = MessageKind::StationMessage;
    // A binned policy (4 × 256 bins) or a recorded walk cycle (a few hundred samples × 2 × 10 joints)
    // must fit; anything larger is not something the station legitimately sends.
    const MAX_SIZE: usize = 64 * 1024;
}

impl WireMessage for AgentMessage {
    const KIND: MessageKind = MessageKind::AgentMessage;
    const MAX_SIZE: usize = 4 * 1024;
}

impl WireMessage for StationDatagram {
    const KIND: MessageKind = MessageKind::StationDatagram;
    const MAX_SIZE: usize = 128;
}

impl WireMessage for AgentDatagram {
    const KIND: MessageKind = MessageKind::AgentDatagram;
    // Below the smallest QUIC datagram payload a path must carry (1200-byte packets minus headers).
    const MAX_SIZE: usize = 1100;
}

/// Encode `message` into `out` (cleared first). Reuses `out`'s capacity, so a warm buffer does not allocate.
pub fn encode<M: WireMessage>(message: &M, out: &mut Vec<u8>) -> Result<(), WireError> {
    let mut buffer = std::mem::take(out);
    buffer.clear();
    buffer.push(WIRE_VERSION);
    let buffer = postcard::to_extend(message, buffer).map_err(|error| WireError::Encode {
        kind: M::KIND,
        reason: error.to_string(),
    })?;
    if buffer.len() > M::MAX_SIZE {
        return Err(WireError::Oversized {
            kind: M::KIND,
            size: buffer.len(),
            max: M::MAX_SIZE,
        });
    }
    *out = buffer;
    Ok(())
}

/// Decode one whole message from `bytes`: version byte, bound, body, and nothing after it.
pub fn decode<M: WireMessage>(bytes: &[u8]) -> Result<M, WireError> {
    let kind = M::KIND;
    let Some((&version, body)) = bytes.split_first() else {
        return Err(WireError::Empty { kind });
    };
    if bytes.len() > M::MAX_SIZE {
        return Err(WireError::Oversized {
            kind,
            size: bytes.len(),
            max: M::MAX_SIZE,
        });
    }
    if version != WIRE_VERSION {
        return Err(WireError::WrongVersion {
            kind,
            found: version,
            expected: WIRE_VERSION,
        });
    }
    let (message, rest) = postcard::take_from_bytes::<M>(body).map_err(|error| WireError::Malformed {
        kind,
        reason: error.to_string(),
    })?;
    if !rest.is_empty() {
        return Err(WireError::TrailingBytes {
            kind,
            count: rest.len(),
        });
    }
    Ok(message)
}

#[cfg(test)]
mod tests;
