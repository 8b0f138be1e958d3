//! "Decode never panics": arbitrary bytes and mutations of valid frames (flipped, overwritten, inserted and
//! removed bytes) only ever produce a value or a `LolaError`, and whatever decodes is finite.

// An integration-test crate is test code throughout, helpers included.
#![allow(clippy::unwrap_used)]

use proptest::prelude::*;
use protocol::lola::{
    ActuatorMessage, Leds, SENSOR_MESSAGE_SIZE, complete_message_length, decode_actuator_message,
    decode_sensor_message, encode_actuator_message, encode_sensor_message, simulator_robot_config,
};
use protocol::{Actuation, BodySensors, Joints};

fn valid_sensor_frame() -> Vec<u8> {
    let mut sensors = BodySensors::default();
    sensors.imu.accelerometer.z = -9.81;
    sensors.position = Joints::from_lola_array(std::array::from_fn(|i| i as f32 * 0.1));
    encode_sensor_message(&sensors, &simulator_robot_config())
        .unwrap()
        .to_vec()
}

fn valid_actuator_frame() -> Vec<u8> {
    let mut message = ActuatorMessage::from(Actuation::default());
    message.leds = Some(Leds::default());
    message.sonar = Some([true, false]);
    let mut bytes = Vec::new();
    encode_actuator_message(&message, &mut bytes);
    bytes
}

/// One edit of a byte string.
#[derive(Debug, Clone)]
enum Mutation {
    Set(usize, u8),
    Flip(usize, u8),
    Insert(usize, u8),
    Remove(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), any::<u8>()).prop_map(|(at, value)| Mutation::Set(at, value)),
        4 => (any::<usize>(), 0u8..8).prop_map(|(at, bit)| Mutation::Flip(at, 1 << bit)),
        1 => (any::<usize>(), any::<u8>()).prop_map(|(at, value)| Mutation::Insert(at, value)),
        1 => any::<usize>().prop_map(Mutation::Remove),
    ]
}

fn mutate(mut bytes: Vec<u8>, mutations: &[Mutation]) -> Vec<u8> {
    for mutation in mutations {
        let length = bytes.len().max(1);
        match *mutation {
            Mutation::Set(at, value) => {
                if let Some(byte) = bytes.get_mut(at % length) {
                    *byte = value;
                }
            }
            Mutation::Flip(at, mask) => {
                if let Some(byte) = bytes.get_mut(at % length) {
                    *byte ^= mask;
                }
            }
            Mutation::Insert(at, value) => bytes.insert(at % (bytes.len() + 1), value),
            Mutation::Remove(at) => {
                if !bytes.is_empty() {
                    bytes.remove(at % length);
                }
            }
        }
    }
    bytes
}

fn check_sensor(bytes: &[u8]) {
    if let Ok((sensors, _)) = decode_sensor_message(bytes) {
        assert_eq!(bytes.len(), SENSOR_MESSAGE_SIZE);
        assert!(sensors.imu.is_finite());
        assert!(
            sensors
                .position
                .to_lola_array()
                .iter()
                .all(|value| value.is_finite())
        );
    }
}

fn check_actuator(bytes: &[u8]) {
    if let Ok(message) = decode_actuator_message(bytes) {
        assert_eq!(message.check_finite(), Ok(()));
        assert_eq!(complete_message_length(bytes), Ok(Some(bytes.len())));
    }
    if let Ok(Some(length)) = complete_message_length(bytes) {
        assert!(length <= bytes.len());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..1200)) {
        check_sensor(&bytes);
        check_actuator(&bytes);
    }

    #[test]
    fn arbitrary_896_byte_frames_never_panic(bytes in proptest::collection::vec(any::<u8>(), 896)) {
        check_sensor(&bytes);
    }

    #[test]
    fn mutated_sensor_frames_never_panic(mutations in proptest::collection::vec(mutation(), 1..6)) {
        let bytes = mutate(valid_sensor_frame(), &mutations);
        check_sensor(&bytes);
        check_actuator(&bytes);
    }

    #[test]
    fn mutated_actuator_frames_never_panic(mutations in proptest::collection::vec(mutation(), 1..6)) {
        let bytes = mutate(valid_actuator_frame(), &mutations);
        check_actuator(&bytes);
        check_sensor(&bytes);
    }
}

#[test]
fn every_single_byte_overwrite_of_a_sensor_frame_is_handled() {
    // Exhaustive over position and a few telling values: markers of each type, NaN's first byte, 0xc1.
    let frame = valid_sensor_frame();
    let mut errors = 0usize;
    for at in 0..frame.len() {
        for value in [
            0x00, 0x7f, 0x80, 0x8f, 0x9f, 0xbf, 0xc1, 0xca, 0xcb, 0xdc, 0xdd, 0xdf, 0xff,
        ] {
            let mut bytes = frame.clone();
            bytes[at] = value;
            check_sensor(&bytes);
            errors += usize::from(decode_sensor_message(&bytes).is_err());
        }
    }
    // Most overwrites of a structural byte must be caught, which shows the check is not vacuous.
    assert!(errors > 1000, "only {errors} overwrites were rejected");
}
