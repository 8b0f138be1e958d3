//! Fuzz target: the reliable stream's frame decoder. The input is cut into chunks (the first byte sets the
//! chunk length) and pushed as a QUIC stream would deliver it, for both stream message kinds. The decoder
//! must never panic, never buffer beyond one bounded frame plus one chunk, and stay poisoned once poisoned.

#![no_main]

use libfuzzer_sys::fuzz_target;
use protocol::wire::{FrameDecoder, LENGTH_PREFIX_SIZE, WireMessage};
use protocol::{AgentMessage, StationMessage};

fn check<M: WireMessage>(chunk_length: usize, stream: &[u8]) {
    let mut decoder = FrameDecoder::<M>::new();
    for chunk in stream.chunks(chunk_length) {
        decoder.push(chunk);
        loop {
            let poisoned_before = decoder.is_poisoned();
            match decoder.next_message() {
                Ok(Some(_)) => assert!(!poisoned_before),
                Ok(None) => break,
                Err(_) if decoder.is_poisoned() => break,
                Err(_) => assert!(!poisoned_before),
            }
        }
        assert!(decoder.buffered() <= LENGTH_PREFIX_SIZE + M::MAX_SIZE + chunk.len());
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&selector, stream)) = data.split_first() else {
        return;
    };
    let chunk_length = usize::from(selector & 0x3f) + 1;
    if selector & 0x80 == 0 {
        check::<StationMessage>(chunk_length, stream);
    } else {
        check::<AgentMessage>(chunk_length, stream);
    }
});
