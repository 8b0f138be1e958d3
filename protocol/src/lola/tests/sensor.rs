//! Sensor message tests: hand-assembled frames decode to the documented fields, the encoder reproduces them
//! byte for byte, and every kind of malformed frame gets the error that names what is wrong.

use super::hand::{LOLA_ORDER, sample_arrays, sample_typed, sensor_message};
use crate::body::RobotConfig;
use crate::lola::{
    LolaError, SENSOR_MESSAGE_SIZE, canonical_robot_config, decode_sensor_message, encode_sensor_message,
};

#[test]
fn hand_assembled_frame_is_896_bytes_and_decodes_field_by_field() {
    let hand = sensor_message(&LOLA_ORDER, &sample_arrays());
    assert_eq!(hand.bytes.len(), SENSOR_MESSAGE_SIZE);
    assert_eq!(
        &hand.bytes[..11],
        &[0x8d, 0xa9, b'S', b't', b'i', b'f', b'f', b'n', b'e', b's', b's']
    );
    let (sensors, config) = decode_sensor_message(&hand.bytes).unwrap();
    let (expected_sensors, expected_config) = sample_typed();
    assert_eq!(sensors, expected_sensors);
    assert_eq!(config, expected_config);
    // Spot checks through the named fields, against the LoLA layout tables.
    assert_eq!(sensors.position.legs.left.hip_roll, -1.0 + 8.0 * 0.08);
    assert_eq!(sensors.temperature.right_arm.hand, 54.0);
    assert_eq!(sensors.status.legs.right.hip_roll, 1);
    assert_eq!(sensors.fsr.right.rear_left, 0.7);
    assert_eq!(sensors.battery.current, -1.25);
    assert_eq!(sensors.imu.angles.pitch, -0.07);
}

#[test]
fn accelerometer_keeps_lola_sign_upright_z_is_negative() {
    let (sensors, _) = decode_sensor_message(&sensor_message(&LOLA_ORDER, &sample_arrays()).bytes).unwrap();
    assert_eq!(sensors.imu.accelerometer.z, -9.81);
    assert_eq!(sensors.imu.accelerometer.x, 0.12);
    let bytes = encode_sensor_message(&sensors, &sample_typed().1).unwrap();
    assert_eq!(
        decode_sensor_message(&bytes).unwrap().0.imu.accelerometer.z,
        -9.81
    );
}

#[test]
fn encoder_reproduces_the_hand_assembled_bytes() {
    let (sensors, config) = sample_typed();
    let bytes = encode_sensor_message(&sensors, &config).unwrap();
    assert_eq!(
        bytes.as_slice(),
        sensor_message(&LOLA_ORDER, &sample_arrays()).bytes.as_slice()
    );
}

#[test]
fn encoder_layout_is_identical_whatever_the_values() {
    let (mut sensors, config) = sample_typed();
    let reference = encode_sensor_message(&sensors, &config).unwrap();
    sensors.position = crate::joints::Joints::splat(-f32::MAX);
    sensors.imu.accelerometer.z = f32::MIN_POSITIVE;
    sensors.touch = [0.0; 14];
    sensors.battery.charge = 1e30;
    let changed = encode_sensor_message(&sensors, &config).unwrap();
    let payloads = sensor_message(&LOLA_ORDER, &sample_arrays()).float_payloads;
    for index in 0..SENSOR_MESSAGE_SIZE {
        if reference[index] != changed[index] {
            assert!(
                payloads.contains(&index),
                "byte {index} outside a float payload changed"
            );
        }
    }
    assert_ne!(reference, changed);
}

#[test]
fn keys_in_any_order_decode_the_same() {
    let mut reversed = LOLA_ORDER;
    reversed.reverse();
    let mut rotated = LOLA_ORDER;
    rotated.rotate_left(5);
    for order in [reversed, rotated] {
        let hand = sensor_message(&order, &sample_arrays());
        assert_eq!(
            decode_sensor_message(&hand.bytes).unwrap(),
            sample_typed(),
            "{order:?}"
        );
    }
}

#[test]
fn wrong_sizes_are_refused_with_both_sizes() {
    let bytes = sensor_message(&LOLA_ORDER, &sample_arrays()).bytes;
    for length in [0, 1, 895, 897, 2 * SENSOR_MESSAGE_SIZE] {
        let mut input = bytes.clone();
        input.resize(length, 0);
        let error = decode_sensor_message(&input).unwrap_err();
        assert_eq!(
            error,
            LolaError::WrongSize {
                expected: 896,
                actual: length
            }
        );
        assert!(error.to_string().contains(&format!("{length} bytes")), "{error}");
    }
}

/// Replace the first occurrence of `from` with `to` (same length) in the message.
fn patch(bytes: &mut [u8], from: &[u8], to: &[u8]) {
    let at = bytes
        .windows(from.len())
        .position(|window| window == from)
        .unwrap();
    bytes[at..at + to.len()].copy_from_slice(to);
}

#[test]
fn a_missing_key_is_named_and_unknown_keys_are_skipped() {
    let mut bytes = sensor_message(&LOLA_ORDER, &sample_arrays()).bytes;
    patch(&mut bytes, b"Touch", b"Tauch");
    let error = decode_sensor_message(&bytes).unwrap_err();
    assert_eq!(error, LolaError::MissingKey { key: "Touch" });
    assert!(error.to_string().contains("`Touch`"));
}

#[test]
fn a_repeated_key_is_refused() {
    let mut order = LOLA_ORDER;
    order.reverse();
    let mut bytes = sensor_message(&order, &sample_arrays()).bytes;
    // "Angles" and "Status" have the same length; Status now comes twice, the second time before its value.
    patch(&mut bytes, b"\xa6Angles", b"\xa6Status");
    assert_eq!(
        decode_sensor_message(&bytes).unwrap_err(),
        LolaError::DuplicateKey { key: "Status" }
    );
}

#[test]
fn nan_and_infinity_name_key_and_index() {
    let mut arrays = sample_arrays();
    arrays.position[3] = f32::NAN;
    let error = decode_sensor_message(&sensor_message(&LOLA_ORDER, &arrays).bytes).unwrap_err();
    assert!(matches!(error, LolaError::NonFinite { key: "Position", index: 3, value } if value.is_nan()));
    assert!(error.to_string().contains("`Position`[3]"), "{error}");
    let mut arrays = sample_arrays();
    arrays.gyroscope[2] = f32::NEG_INFINITY;
    let error = decode_sensor_message(&sensor_message(&LOLA_ORDER, &arrays).bytes).unwrap_err();
    assert_eq!(
        error,
        LolaError::NonFinite {
            key: "Gyroscope",
            index: 2,
            value: f64::NEG_INFINITY
        }
    );
}

#[test]
fn float64_values_are_accepted() {
    let mut arrays = sample_arrays();
    // A float64 is 4 bytes longer than a float32: shorten the body ID by 4 to stay at 896 bytes.
    arrays.config[0] = "P0000074A05S9480";
    let mut hand = sensor_message(&LOLA_ORDER, &arrays);
    // Battery[3] is the 104th float of the message (after four 25-arrays and Battery[0..3]).
    let marker = hand.float_payloads[103 * 4] - 1;
    let value_bits = u32::from_be_bytes(hand.bytes[marker + 1..marker + 5].try_into().unwrap());
    let mut replacement = vec![0xcb];
    replacement.extend_from_slice(&f64::from(f32::from_bits(value_bits)).to_be_bytes());
    hand.bytes.splice(marker..marker + 5, replacement);
    assert_eq!(hand.bytes.len(), SENSOR_MESSAGE_SIZE);
    let (sensors, config) = decode_sensor_message(&hand.bytes).unwrap();
    assert_eq!(config.body_id, "P0000074A05S9480");
    assert_eq!(sensors.current, sample_typed().0.current);
    assert_eq!(sensors.battery, sample_typed().0.battery);
}

#[test]
fn float64_beyond_float32_range_is_refused() {
    let mut arrays = sample_arrays();
    arrays.config[0] = "P0000074A05S9480";
    let mut hand = sensor_message(&LOLA_ORDER, &arrays);
    let marker = hand.float_payloads[0] - 1; // Stiffness[0]
    let mut replacement = vec![0xcb];
    replacement.extend_from_slice(&1e300f64.to_be_bytes());
    hand.bytes.splice(marker..marker + 5, replacement);
    let error = decode_sensor_message(&hand.bytes).unwrap_err();
    assert_eq!(
        error,
        LolaError::NonFinite {
            key: "Stiffness",
            index: 0,
            value: 1e300
        }
    );
}

#[test]
fn trailing_bytes_are_refused() {
    let mut arrays = sample_arrays();
    arrays.config[2] = "20411S0000000000001";
    let mut bytes = sensor_message(&LOLA_ORDER, &arrays).bytes;
    bytes.push(0xc0);
    assert_eq!(
        decode_sensor_message(&bytes).unwrap_err(),
        LolaError::TrailingBytes {
            offset: 895,
            count: 1
        }
    );
}

#[test]
fn wrong_array_length_and_wrong_markers_are_named() {
    let mut bytes = sensor_message(&LOLA_ORDER, &sample_arrays()).bytes;
    patch(&mut bytes, b"Accelerometer\x93", b"Accelerometer\x92");
    assert_eq!(
        decode_sensor_message(&bytes).unwrap_err(),
        LolaError::WrongArrayLength {
            key: "Accelerometer",
            expected: 3,
            actual: 2
        }
    );
    let mut bytes = sensor_message(&LOLA_ORDER, &sample_arrays()).bytes;
    patch(
        &mut bytes,
        b"Status\xdc\x00\x19\x00\x01",
        b"Status\xdc\x00\x19\x00\xcc",
    );
    let error = decode_sensor_message(&bytes).unwrap_err();
    assert!(
        matches!(error, LolaError::UnexpectedMarker { marker: 0xcc, .. })
            && error.to_string().contains("`Status`[1]"),
        "{error}"
    );
}

#[test]
fn robot_config_must_be_utf8_strings() {
    let mut bytes = sensor_message(&LOLA_ORDER, &sample_arrays()).bytes;
    patch(&mut bytes, b"P0000074", b"P\xff\xfe0074");
    let error = decode_sensor_message(&bytes).unwrap_err();
    assert!(matches!(error, LolaError::NotUtf8 { .. }) && error.to_string().contains("`RobotConfig`[0]"));
}

#[test]
fn encoder_refuses_configs_that_do_not_fill_896_bytes() {
    let (sensors, _) = sample_typed();
    let short = RobotConfig {
        body_id: "SIM".into(),
        body_version: "6.0.0".into(),
        head_id: "SIM".into(),
        head_version: "6.0.0".into(),
    };
    let error = encode_sensor_message(&sensors, &short).unwrap_err();
    assert!(matches!(
        error,
        LolaError::RobotConfigWidth {
            encoded: 20,
            required: 54,
            body_id: 3,
            ..
        }
    ));
    assert!(error.to_string().contains("canonical_robot_config"), "{error}");
    let canonical = canonical_robot_config(&short);
    assert_eq!(canonical.body_id, "SIM                 ");
    let bytes = encode_sensor_message(&sensors, &canonical).unwrap();
    assert_eq!(decode_sensor_message(&bytes).unwrap().1, canonical);
}

#[test]
fn canonical_config_truncates_at_character_boundaries() {
    let long = RobotConfig {
        body_id: "ÄÄÄÄÄÄÄÄÄÄÄÄÄÄÄÄÄÄÄÄÄÄ".into(), // 2 bytes each: 20 bytes hold exactly 10
        body_version: "6.0.0-rc1".into(),
        head_id: "€€€€€€€€€€".into(), // 3 bytes each: 6 fit in 18 bytes, then 2 spaces
        head_version: "".into(),
    };
    let canonical = canonical_robot_config(&long);
    assert_eq!(canonical.body_id, "ÄÄÄÄÄÄÄÄÄÄ");
    assert_eq!(canonical.body_version, "6.0.0");
    assert_eq!(canonical.head_id, "€€€€€€  ");
    assert_eq!(canonical.head_version, "     ");
    assert!(encode_sensor_message(&sample_typed().0, &canonical).is_ok());
}

#[test]
fn encoder_refuses_nan_and_status_beyond_fixint() {
    let (mut sensors, config) = sample_typed();
    sensors.fsr.right.rear_right = f32::NAN;
    assert!(matches!(
        encode_sensor_message(&sensors, &config),
        Err(LolaError::NonFinite {
            key: "FSR",
            index: 7,
            ..
        })
    ));
    let (mut sensors, config) = sample_typed();
    sensors.status.right_arm.hand = 200;
    assert_eq!(
        encode_sensor_message(&sensors, &config).unwrap_err(),
        LolaError::StatusTooLarge {
            index: 24,
            value: 200
        }
    );
}
