//! Property tests of the LoLA codec: any finite sensor frame with a canonical `RobotConfig` encodes to
//! exactly 896 bytes and decodes back bit for bit; any actuator message round-trips through its encoding.

// An integration-test crate is test code throughout, helpers included.
#![allow(clippy::unwrap_used)]

use proptest::prelude::*;
use protocol::lola::{
    ActuatorMessage, EyeLeds, Leds, Rgb, SENSOR_MESSAGE_SIZE, canonical_robot_config,
    decode_actuator_message, decode_sensor_message, encode_actuator_message, encode_sensor_message,
};
use protocol::{Battery, BodySensors, Fsr, Imu, Joints, RobotConfig, TorsoAngles, Vector3};

fn finite() -> BoxedStrategy<f32> {
    prop_oneof![
        any::<f32>().prop_filter("finite", |value| value.is_finite()),
        Just(0.0f32),
        Just(-0.0f32),
        Just(-9.81f32),
        Just(f32::MAX),
        Just(f32::MIN_POSITIVE),
    ]
    .boxed()
}

// Boxed, because the nested value trees of 25-arrays otherwise overflow a test thread's stack.
fn joints() -> BoxedStrategy<Joints<f32>> {
    proptest::array::uniform25(finite())
        .prop_map(Joints::from_lola_array)
        .boxed()
}

fn vector() -> impl Strategy<Value = Vector3> {
    proptest::array::uniform3(finite()).prop_map(|[x, y, z]| Vector3::new(x, y, z))
}

fn sensors() -> impl Strategy<Value = BodySensors> {
    let imu =
        (vector(), vector(), finite(), finite()).prop_map(|(accelerometer, gyroscope, roll, pitch)| Imu {
            accelerometer,
            gyroscope,
            angles: TorsoAngles { roll, pitch },
        });
    let battery =
        proptest::array::uniform4(finite()).prop_map(|[charge, status, current, temperature]| Battery {
            charge,
            status,
            current,
            temperature,
        });
    let status = proptest::array::uniform25(0u8..=127).prop_map(Joints::from_lola_array);
    (
        imu,
        (joints(), joints(), joints(), joints()),
        status,
        proptest::array::uniform8(finite()).prop_map(Fsr::from_array),
        battery,
        proptest::array::uniform14(finite()),
        proptest::array::uniform2(finite()),
    )
        .prop_map(
            |(imu, (position, stiffness, current, temperature), status, fsr, battery, touch, sonar)| {
                BodySensors {
                    imu,
                    position,
                    stiffness,
                    current,
                    temperature,
                    status,
                    fsr,
                    battery,
                    touch,
                    sonar,
                }
            },
        )
}

fn config() -> impl Strategy<Value = RobotConfig> {
    (".{0,30}", ".{0,8}", ".{0,30}", ".{0,8}").prop_map(|(body_id, body_version, head_id, head_version)| {
        canonical_robot_config(&RobotConfig {
            body_id,
            body_version,
            head_id,
            head_version,
        })
    })
}

fn rgb() -> impl Strategy<Value = Rgb> {
    proptest::array::uniform3(finite()).prop_map(|[red, green, blue]| Rgb { red, green, blue })
}

fn eye() -> impl Strategy<Value = EyeLeds> {
    (
        proptest::array::uniform8(finite()),
        proptest::array::uniform8(finite()),
        proptest::array::uniform8(finite()),
    )
        .prop_map(|(red, green, blue)| EyeLeds { red, green, blue })
}

fn leds() -> BoxedStrategy<Leds> {
    (
        (rgb(), rgb(), rgb()),
        (
            proptest::array::uniform10(finite()),
            proptest::array::uniform10(finite()),
        ),
        (eye(), eye()),
        proptest::array::uniform12(finite()),
    )
        .prop_map(
            |((chest, left_foot, right_foot), (left_ear, right_ear), (left_eye, right_eye), skull)| Leds {
                chest,
                left_foot,
                right_foot,
                left_ear,
                right_ear,
                left_eye,
                right_eye,
                skull,
            },
        )
        .boxed()
}

fn actuator() -> impl Strategy<Value = ActuatorMessage> {
    (
        proptest::option::of(joints()),
        proptest::option::of(joints()),
        proptest::option::of(leds()),
        proptest::option::of(any::<[bool; 2]>()),
    )
        .prop_map(|(position, stiffness, leds, sonar)| ActuatorMessage {
            position,
            stiffness,
            leds,
            sonar,
        })
}

proptest! {
    #[test]
    fn sensor_frames_round_trip_at_896_bytes(sensors in sensors(), config in config()) {
        let bytes = encode_sensor_message(&sensors, &config).unwrap();
        prop_assert_eq!(bytes.len(), SENSOR_MESSAGE_SIZE);
        let (decoded, decoded_config) = decode_sensor_message(&bytes).unwrap();
        prop_assert_eq!(decoded, sensors);
        prop_assert_eq!(&decoded_config, &config);
        // Re-encoding gives the same bytes, so every float came back bit for bit (-0.0 included).
        prop_assert_eq!(encode_sensor_message(&decoded, &config).unwrap(), bytes);
    }

    #[test]
    fn actuator_messages_round_trip(message in actuator()) {
        let mut bytes = Vec::new();
        encode_actuator_message(&message, &mut bytes);
        prop_assert_eq!(decode_actuator_message(&bytes).unwrap(), message);
        prop_assert_eq!(protocol::lola::complete_message_length(&bytes).unwrap(), Some(bytes.len()));
    }
}
