//! Fuzz target: the LoLA sensor decoder never panics, and whatever it accepts re-encodes (when its
//! `RobotConfig` fits the canonical layout) into a frame that decodes to the same values.

#![no_main]

use libfuzzer_sys::fuzz_target;
use protocol::lola::{decode_sensor_message, encode_sensor_message};

fuzz_target!(|data: &[u8]| {
    if let Ok((sensors, config)) = decode_sensor_message(data) {
        if let Ok(bytes) = encode_sensor_message(&sensors, &config) {
            assert_eq!(decode_sensor_message(&bytes), Ok((sensors, config)));
        }
    }
});
