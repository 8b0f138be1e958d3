//! Fuzz target: the LoLA actuator decoder and the stream splitter never panic, they agree on where a
//! message ends, and whatever decodes re-encodes into bytes that decode to the same message.

#![no_main]

use libfuzzer_sys::fuzz_target;
use protocol::lola::{complete_message_length, decode_actuator_message, encode_actuator_message};

fuzz_target!(|data: &[u8]| {
    let length = complete_message_length(data);
    if let Ok(message) = decode_actuator_message(data) {
        assert_eq!(length, Ok(Some(data.len())));
        let mut bytes = Vec::new();
        encode_actuator_message(&message, &mut bytes);
        assert_eq!(decode_actuator_message(&bytes), Ok(message));
    }
    if let Ok(Some(end)) = length {
        assert!(end <= data.len());
    }
});
