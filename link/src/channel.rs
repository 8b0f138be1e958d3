//! Typed message I/O over one QUIC connection: framed messages on the reliable stream, single messages in
//! datagrams. Bad input is counted in [`DropCounters`] and skipped; only an unusable stream (an oversized
//! length prefix, or the stream closing) ends the reader.

use std::marker::PhantomData;
use std::sync::Arc;

use protocol::wire::{self, FrameDecoder, WireMessage};

use crate::counters::DropCounters;
use crate::error::LinkError;

/// Writes framed messages of kind `M` to the reliable stream.
#[derive(Debug)]
pub struct MessageWriter<M> {
    stream: quinn::SendStream,
    buffer: Vec<u8>,
    kind: PhantomData<fn(M)>,
}

impl<M: WireMessage> MessageWriter<M> {
    /// Wrap a send stream.
    pub fn new(stream: quinn::SendStream) -> Self {
        MessageWriter {
            stream,
            buffer: Vec::new(),
            kind: PhantomData,
        }
    }

    /// Write bytes as they are, unframed: for tests that need to send what no encoder produces.
    pub async fn send_raw(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        self.stream
            .write_all(bytes)
            .await
            .map_err(|error| LinkError::Connection(format!("writing the command stream: {error}")))
    }

    /// Send one message.
    pub async fn send(&mut self, message: &M) -> Result<(), LinkError> {
        self.buffer.clear();
        wire::encode_frame(message, &mut self.buffer)?;
        self.stream
            .write_all(&self.buffer)
            .await
            .map_err(|error| LinkError::Connection(format!("writing the command stream: {error}")))
    }
}

/// Reads framed messages of kind `M` from the reliable stream.
#[derive(Debug)]
pub struct MessageReader<M> {
    stream: quinn::RecvStream,
    decoder: FrameDecoder<M>,
    chunk: Vec<u8>,
    counters: Arc<DropCounters>,
}

impl<M: WireMessage> MessageReader<M> {
    /// Wrap a receive stream, counting bad frames into `counters`.
    pub fn new(stream: quinn::RecvStream, counters: Arc<DropCounters>) -> Self {
        MessageReader {
            stream,
            decoder: FrameDecoder::new(),
            chunk: vec![0; 16 * 1024],
            counters,
        }
    }

    /// The next valid message; `Ok(None)` when the peer closed the stream.
    pub async fn next(&mut self) -> Result<Option<M>, LinkError> {
        loop {
            match self.decoder.next_message() {
                Ok(Some(message)) => return Ok(Some(message)),
                Ok(None) => {}
                Err(error) => {
                    self.counters.wire_error(&error);
                    if self.decoder.is_poisoned() {
                        return Err(LinkError::Connection(format!("command stream unusable: {error}")));
                    }
                    continue;
                }
            }
            let read = self
                .stream
                .read(&mut self.chunk)
                .await
                .map_err(|error| LinkError::Connection(format!("reading the command stream: {error}")))?;
            match read {
                Some(count) => self.decoder.push(&self.chunk[..count]),
                None => return Ok(None),
            }
        }
    }
}

/// Encode `message` into `buffer` and send it as one datagram. A full send buffer drops the datagram,
/// which is what latest-value-wins wants.
pub fn send_datagram<M: WireMessage>(
    connection: &quinn::Connection,
    message: &M,
    buffer: &mut Vec<u8>,
) -> Result<(), LinkError> {
    wire::encode(message, buffer)?;
    connection
        .send_datagram(buffer.clone().into())
        .map_err(|error| LinkError::Connection(format!("sending a datagram: {error}")))
}

/// The next datagram that decodes as `M`; bad ones are counted and skipped. Errors when the connection ends.
pub async fn receive_datagram<M: WireMessage>(
    connection: &quinn::Connection,
    counters: &DropCounters,
) -> Result<M, LinkError> {
    loop {
        let bytes = connection
            .read_datagram()
            .await
            .map_err(|error| LinkError::Connection(format!("reading datagrams: {error}")))?;
        match wire::decode::<M>(&bytes) {
            Ok(message) => return Ok(message),
            Err(error) => counters.wire_error(&error),
        }
    }
}
