//! Length-prefixed framing for the reliable stream: a little-endian `u32` byte count, then one encoded
//! message (version byte included).
//!
//! The decoder is sans-IO: push whatever the stream delivered, then pull whole messages. A length prefix
//! beyond the kind's bound means the stream can no longer be trusted to stay in step, so the decoder
//! refuses everything after it and the caller closes the connection. A malformed body inside a correctly
//! sized frame is reported and skipped, because the frame boundary is still known.

use std::marker::PhantomData;

use super::{WireError, WireMessage, decode, encode};

/// Bytes of the length prefix.
pub const LENGTH_PREFIX_SIZE: usize = 4;

/// Append `message` to `out` as one frame (prefix and encoding). `out` keeps what it held before.
pub fn encode_frame<M: WireMessage>(message: &M, out: &mut Vec<u8>) -> Result<(), WireError> {
    let mut body = Vec::new();
    encode(message, &mut body)?;
    let length = u32::try_from(body.len()).map_err(|_| WireError::Oversized {
        kind: M::KIND,
        size: body.len(),
        max: M::MAX_SIZE,
    })?;
    out.extend_from_slice(&length.to_le_bytes());
    out.extend_from_slice(&body);
    Ok(())
}

/// Reassembles frames of one message kind from stream chunks.
#[derive(Debug)]
pub struct FrameDecoder<M> {
    buffer: Vec<u8>,
    poisoned: Option<WireError>,
    kind: PhantomData<fn() -> M>,
}

impl<M: WireMessage> Default for FrameDecoder<M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<M: WireMessage> FrameDecoder<M> {
    /// An empty decoder.
    pub fn new() -> Self {
        FrameDecoder {
            buffer: Vec::new(),
            poisoned: None,
            kind: PhantomData,
        }
    }

    /// Add bytes received from the stream. Ignored once the stream is poisoned.
    pub fn push(&mut self, bytes: &[u8]) {
        if self.poisoned.is_none() {
            self.buffer.extend_from_slice(bytes);
        }
    }

    /// Bytes buffered but not yet part of a whole frame.
    pub fn buffered(&self) -> usize {
        self.buffer.len()
    }

    /// Whether an oversized length prefix has made the stream unusable.
    pub fn is_poisoned(&self) -> bool {
        self.poisoned.is_some()
    }

    /// The next whole message: `Ok(None)` when more bytes are needed, `Err` for a bad frame. After an
    /// oversized prefix every call returns that same error.
    pub fn next_message(&mut self) -> Result<Option<M>, WireError> {
        if let Some(error) = &self.poisoned {
            return Err(error.clone());
        }
        let Some(prefix) = self.buffer.first_chunk::<LENGTH_PREFIX_SIZE>() else {
            return Ok(None);
        };
        let length = u32::from_le_bytes(*prefix) as usize;
        if length > M::MAX_SIZE {
            let error = WireError::Oversized {
                kind: M::KIND,
                size: length,
                max: M::MAX_SIZE,
            };
            self.buffer = Vec::new();
            self.poisoned = Some(error.clone());
            return Err(error);
        }
        let end = LENGTH_PREFIX_SIZE + length;
        if self.buffer.len() < end {
            return Ok(None);
        }
        let result = decode::<M>(&self.buffer[LENGTH_PREFIX_SIZE..end]);
        self.buffer.drain(..end);
        result.map(Some)
    }
}
