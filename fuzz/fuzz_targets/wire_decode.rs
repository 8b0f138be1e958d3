//! Fuzz target: the station↔agent wire decoder. The first input byte chooses the message kind and whether
//! the rest is decoded as it stands (garbage, wrong versions, oversized inputs) or behind a correct version
//! byte, truncated to the kind's bound, so that most inputs pass the framing checks and reach postcard.
//! Whatever decodes must re-encode, and the re-encoding must decode to the same bytes again.

#![no_main]

use libfuzzer_sys::fuzz_target;
use protocol::wire::{self, WIRE_VERSION, WireMessage};
use protocol::{AgentDatagram, AgentMessage, StationDatagram, StationMessage};

fn check<M: WireMessage>(body: &[u8], framed: bool) {
    let mut bytes = Vec::with_capacity(body.len() + 1);
    if framed {
        bytes.push(WIRE_VERSION);
        bytes.extend_from_slice(&body[..body.len().min(M::MAX_SIZE - 1)]);
    } else {
        bytes.extend_from_slice(body);
    }
    if let Ok(message) = wire::decode::<M>(&bytes) {
        let mut first = Vec::new();
        // A decoded message always fits its bound, because the input did.
        assert!(wire::encode(&message, &mut first).is_ok());
        let again: M = match wire::decode(&first) {
            Ok(again) => again,
            Err(error) => panic!("re-encoded message does not decode: {error}"),
        };
        let mut second = Vec::new();
        assert!(wire::encode(&again, &mut second).is_ok());
        // Bytes, not values: a NaN decodes fine but is not equal to itself.
        assert_eq!(first, second);
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&selector, body)) = data.split_first() else {
        return;
    };
    let framed = selector & 0x80 == 0;
    match selector & 0x03 {
        0 => check::<StationMessage>(body, framed),
        1 => check::<AgentMessage>(body, framed),
        2 => check::<StationDatagram>(body, framed),
        _ => check::<AgentDatagram>(body, framed),
    }
});
