//! Actuator message tests: the 786-byte full message, hand-assembled subsets in any order, and the errors
//! a LoLA server must report for misspelt keys, wrong lengths and NaN.

use super::hand::Hand;
use crate::body::Actuation;
use crate::joints::Joints;
use crate::lola::{
    ActuatorMessage, EyeLeds, FULL_ACTUATOR_MESSAGE_SIZE, Leds, LolaError, Rgb, decode_actuator_message,
    encode_actuator_message,
};

fn sample_leds() -> Leds {
    Leds {
        chest: Rgb {
            red: 1.0,
            green: 0.5,
            blue: 0.25,
        },
        left_foot: Rgb {
            red: 0.1,
            green: 0.2,
            blue: 0.3,
        },
        right_foot: Rgb {
            red: 0.4,
            green: 0.5,
            blue: 0.6,
        },
        left_ear: std::array::from_fn(|i| i as f32 / 10.0),
        right_ear: std::array::from_fn(|i| 1.0 - i as f32 / 10.0),
        left_eye: EyeLeds {
            red: [1.0; 8],
            green: [0.5; 8],
            blue: [0.0; 8],
        },
        right_eye: EyeLeds {
            red: [0.0; 8],
            green: [0.25; 8],
            blue: std::array::from_fn(|i| i as f32 / 8.0),
        },
        skull: std::array::from_fn(|i| (i % 2) as f32),
    }
}

fn sample_joints(offset: f32) -> Joints<f32> {
    Joints::from_lola_array(std::array::from_fn(|i| offset + i as f32 * 0.01))
}

fn full_message() -> ActuatorMessage {
    ActuatorMessage {
        position: Some(sample_joints(-0.5)),
        stiffness: Some(sample_joints(0.7)),
        leds: Some(sample_leds()),
        sonar: Some([true, false]),
    }
}

#[test]
fn full_message_is_786_bytes_and_round_trips() {
    let mut out = Vec::new();
    encode_actuator_message(&full_message(), &mut out);
    assert_eq!(out.len(), FULL_ACTUATOR_MESSAGE_SIZE);
    assert_eq!(out.len(), 786);
    assert_eq!(out[0], 0x8b);
    assert_eq!(decode_actuator_message(&out).unwrap(), full_message());
}

#[test]
fn encoder_replaces_the_buffer_contents() {
    let mut out = vec![1, 2, 3];
    encode_actuator_message(&ActuatorMessage::default(), &mut out);
    assert_eq!(out, [0x80]);
}

#[test]
fn position_and_stiffness_match_hand_assembled_bytes() {
    let position: [f32; 25] = std::array::from_fn(|i| -0.5 + i as f32 * 0.01);
    let stiffness: [f32; 25] = std::array::from_fn(|i| 0.7 + i as f32 * 0.01);
    let mut hand = Hand::default();
    hand.fixmap(2)
        .fixstr("Position")
        .floats(&position)
        .fixstr("Stiffness")
        .floats(&stiffness);
    let message = ActuatorMessage::from(Actuation {
        position: Joints::from_lola_array(position),
        stiffness: Joints::from_lola_array(stiffness),
    });
    let mut out = Vec::new();
    encode_actuator_message(&message, &mut out);
    assert_eq!(out, hand.bytes);
    assert_eq!(out.len(), 1 + 9 + 128 + 10 + 128);
    assert_eq!(decode_actuator_message(&hand.bytes).unwrap(), message);
}

#[test]
fn subsets_in_any_order_decode() {
    let mut hand = Hand::default();
    hand.fixmap(3)
        .fixstr("Sonar")
        .booleans(&[false, true])
        .fixstr("Chest")
        .floats(&[0.0, 1.0, 0.0])
        .fixstr("Stiffness")
        .floats(&[0.25; 25]);
    let message = decode_actuator_message(&hand.bytes).unwrap();
    assert_eq!(message.position, None);
    assert_eq!(message.stiffness, Some(Joints::splat(0.25)));
    assert_eq!(message.sonar, Some([false, true]));
    let leds = message.leds.unwrap();
    assert_eq!(
        leds.chest,
        Rgb {
            red: 0.0,
            green: 1.0,
            blue: 0.0
        }
    );
    assert_eq!(
        leds.skull, [0.0; 12],
        "LED groups the client left out decode as off"
    );
    assert_eq!(
        decode_actuator_message(&[0x80]).unwrap(),
        ActuatorMessage::default()
    );
}

#[test]
fn eye_channels_are_blocks_of_eight() {
    let mut hand = Hand::default();
    let values: [f32; 24] = std::array::from_fn(|i| i as f32);
    hand.fixmap(1).fixstr("LEye").floats(&values);
    let eye = decode_actuator_message(&hand.bytes)
        .unwrap()
        .leds
        .unwrap()
        .left_eye;
    assert_eq!(eye.red[0], 0.0);
    assert_eq!(eye.green[0], 8.0);
    assert_eq!(eye.blue[7], 23.0);
}

#[test]
fn misspelt_keys_wrong_lengths_and_nan_are_refused() {
    let mut hand = Hand::default();
    hand.fixmap(1).fixstr("Stifness").floats(&[0.0; 25]);
    let error = decode_actuator_message(&hand.bytes).unwrap_err();
    assert_eq!(
        error,
        LolaError::UnknownKey {
            key: "Stifness".into()
        }
    );
    assert!(error.to_string().contains("`Stifness`"));

    let mut hand = Hand::default();
    hand.fixmap(1).fixstr("Position").floats(&[0.0; 24]);
    assert_eq!(
        decode_actuator_message(&hand.bytes).unwrap_err(),
        LolaError::WrongArrayLength {
            key: "Position",
            expected: 25,
            actual: 24
        }
    );

    let mut values = [0.0f32; 25];
    values[13] = f32::INFINITY;
    let mut hand = Hand::default();
    hand.fixmap(1).fixstr("Position").floats(&values);
    assert!(matches!(
        decode_actuator_message(&hand.bytes).unwrap_err(),
        LolaError::NonFinite {
            key: "Position",
            index: 13,
            ..
        }
    ));

    let mut hand = Hand::default();
    hand.fixmap(1).fixstr("Sonar").floats(&[1.0, 0.0]);
    assert!(matches!(
        decode_actuator_message(&hand.bytes).unwrap_err(),
        LolaError::UnexpectedMarker { marker: 0xca, .. }
    ));
}

#[test]
fn repeated_keys_trailing_bytes_and_truncation_are_refused() {
    let mut hand = Hand::default();
    hand.fixmap(2)
        .fixstr("Sonar")
        .booleans(&[true, true])
        .fixstr("Sonar")
        .booleans(&[true, true]);
    assert_eq!(
        decode_actuator_message(&hand.bytes).unwrap_err(),
        LolaError::DuplicateKey { key: "Sonar" }
    );

    let mut out = Vec::new();
    encode_actuator_message(&full_message(), &mut out);
    out.push(0x00);
    assert_eq!(
        decode_actuator_message(&out).unwrap_err(),
        LolaError::TrailingBytes {
            offset: 786,
            count: 1
        }
    );
    out.truncate(400);
    assert!(matches!(
        decode_actuator_message(&out).unwrap_err(),
        LolaError::Truncated { offset: 400, .. }
    ));
}

#[test]
fn check_finite_names_the_bad_led() {
    let mut message = full_message();
    assert_eq!(message.check_finite(), Ok(()));
    if let Some(leds) = message.leds.as_mut() {
        leds.right_eye.green[2] = f32::NAN;
    }
    assert!(matches!(
        message.check_finite(),
        Err(LolaError::NonFinite {
            key: "REye",
            index: 10,
            ..
        })
    ));
    let mut message = full_message();
    message.stiffness = Some(Joints::splat(f32::NEG_INFINITY));
    assert!(matches!(
        message.check_finite(),
        Err(LolaError::NonFinite {
            key: "Stiffness",
            index: 0,
            ..
        })
    ));
}
