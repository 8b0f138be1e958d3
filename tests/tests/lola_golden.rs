//! LoLA golden bytes against an independent encoder: `tests/python/lola_reference.py` builds messages with
//! Python's `msgpack` package (float32 forced) from the documented layout, and maps named fields to LoLA
//! array positions on its own. Both directions are checked: our bytes equal Python's and decode to the same
//! values, and Python decodes our bytes (checking size, key order and canonical float32 encoding) back to
//! the values we started from. Requires `python3` with `msgpack` (installed by `./x test`).

// An integration-test crate is test code throughout, helpers included.
#![allow(clippy::unwrap_used, clippy::panic)]

use std::io::Write;
use std::path::PathBuf;
use std::process::{Command, Stdio};

use protocol::lola::{
    ActuatorMessage, EyeLeds, Leds, Rgb, canonical_robot_config, decode_actuator_message,
    decode_sensor_message, encode_actuator_message, encode_sensor_message, simulator_robot_config,
};
use protocol::{Battery, BodySensors, Fsr, Imu, Joints, RobotConfig, TorsoAngles, Vector3};
use serde_json::{Value, json};

/// Run the reference script in `mode` on a JSON list and return its JSON list.
fn reference(mode: &str, input: &Value) -> Vec<Value> {
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("python/lola_reference.py");
    let mut child = Command::new("python3")
        .arg(&script)
        .arg(mode)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|error| panic!("cannot start python3 for {}: {error}", script.display()));
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.to_string().as_bytes())
        .unwrap();
    let output = child.wait_with_output().unwrap();
    assert!(
        output.status.success(),
        "{} {mode} failed (is the msgpack package installed? `pip install -r ci/requirements.txt`): {}",
        script.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    serde_json::from_slice(&output.stdout).unwrap()
}

fn hex_to_bytes(value: &Value) -> Vec<u8> {
    let text = value.as_str().unwrap();
    (0..text.len())
        .step_by(2)
        .map(|at| u8::from_str_radix(&text[at..at + 2], 16).unwrap())
        .collect()
}

fn bytes_to_hex(bytes: &[u8]) -> String {
    bytes.iter().map(|byte| format!("{byte:02x}")).collect()
}

/// A small deterministic generator of finite float32 bit patterns, so samples cover signs, exponents and
/// subnormals without depending on a random crate.
struct Bits(u64);

impl Bits {
    fn next_f32(&mut self) -> f32 {
        loop {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let value = f32::from_bits((self.0 >> 32) as u32);
            if value.is_finite() {
                return value;
            }
        }
    }

    fn joints(&mut self) -> Joints<f32> {
        Joints::from_lola_array(std::array::from_fn(|_| self.next_f32()))
    }

    fn sensors(&mut self) -> BodySensors {
        BodySensors {
            imu: Imu {
                accelerometer: Vector3::new(self.next_f32(), self.next_f32(), self.next_f32()),
                gyroscope: Vector3::new(self.next_f32(), self.next_f32(), self.next_f32()),
                angles: TorsoAngles {
                    roll: self.next_f32(),
                    pitch: self.next_f32(),
                },
            },
            position: self.joints(),
            stiffness: self.joints(),
            current: self.joints(),
            temperature: self.joints(),
            status: Joints::from_lola_array(std::array::from_fn(|index| ((self.0 >> index) % 4) as u8)),
            fsr: Fsr::from_array(std::array::from_fn(|_| self.next_f32())),
            battery: Battery {
                charge: self.next_f32(),
                status: self.next_f32(),
                current: self.next_f32(),
                temperature: self.next_f32(),
            },
            touch: std::array::from_fn(|_| self.next_f32()),
            sonar: [self.next_f32(), self.next_f32()],
        }
    }
}

/// An upright, standing robot with distinct, plausible values in every field.
fn upright_sample() -> BodySensors {
    BodySensors {
        imu: Imu {
            accelerometer: Vector3::new(0.12, -0.34, -9.81),
            gyroscope: Vector3::new(0.01, -0.02, 0.03),
            angles: TorsoAngles {
                roll: 0.05,
                pitch: -0.07,
            },
        },
        position: Joints::from_lola_array(std::array::from_fn(|i| -1.0 + i as f32 * 0.08)),
        stiffness: Joints::from_lola_array(std::array::from_fn(|i| 1.0 - i as f32 / 32.0)),
        current: Joints::from_lola_array(std::array::from_fn(|i| 0.01 * i as f32)),
        temperature: Joints::from_lola_array(std::array::from_fn(|i| 30.0 + i as f32)),
        status: Joints::from_lola_array(std::array::from_fn(|i| (i % 4) as u8)),
        fsr: Fsr::from_array([0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8]),
        battery: Battery {
            charge: 0.87,
            status: 3.0,
            current: -1.25,
            temperature: 35.5,
        },
        touch: [
            1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0,
        ],
        sonar: [0.5, 2.55],
    }
}

fn sensor_samples() -> Vec<(BodySensors, RobotConfig)> {
    let real_looking = RobotConfig {
        body_id: "P0000074A05S94800013".into(),
        body_version: "6.0.0".into(),
        head_id: "20411S0000000000001Z".into(),
        head_version: "6.0.0".into(),
    };
    let unicode = canonical_robot_config(&RobotConfig {
        body_id: "Körper-Ä€".into(),
        body_version: "6.0".into(),
        head_id: "Kopf".into(),
        head_version: "6.0.0".into(),
    });
    let mut samples = vec![
        (upright_sample(), real_looking),
        (BodySensors::default(), simulator_robot_config()),
        (upright_sample(), unicode),
    ];
    let mut bits = Bits(0x5eed);
    samples.extend((0..20).map(|_| (bits.sensors(), simulator_robot_config())));
    samples
}

#[test]
fn sensor_bytes_match_the_python_reference_both_ways() {
    let samples = sensor_samples();
    let items: Vec<Value> = samples
        .iter()
        .map(|(sensors, config)| json!({"sensors": sensors, "config": config}))
        .collect();
    let python_bytes = reference("encode-sensor", &Value::Array(items));
    assert_eq!(python_bytes.len(), samples.len());
    let mut ours_hex = Vec::new();
    for ((sensors, config), python) in samples.iter().zip(&python_bytes) {
        let python = hex_to_bytes(python);
        let ours = encode_sensor_message(sensors, config).unwrap();
        assert_eq!(
            ours.as_slice(),
            python.as_slice(),
            "encoding differs for {sensors:?}"
        );
        assert_eq!(
            decode_sensor_message(&python).unwrap(),
            (*sensors, config.clone())
        );
        ours_hex.push(Value::String(bytes_to_hex(&ours)));
    }
    let decoded = reference("decode-sensor", &Value::Array(ours_hex));
    for ((sensors, config), python) in samples.iter().zip(decoded) {
        let python_sensors: BodySensors = serde_json::from_value(python["sensors"].clone()).unwrap();
        let python_config: RobotConfig = serde_json::from_value(python["config"].clone()).unwrap();
        assert_eq!(&python_sensors, sensors);
        assert_eq!(&python_config, config);
    }
}

#[test]
fn upright_accelerometer_reaches_python_as_negative_z() {
    let bytes = encode_sensor_message(&upright_sample(), &simulator_robot_config()).unwrap();
    let decoded = reference("decode-sensor", &json!([bytes_to_hex(&bytes)]));
    let z = decoded[0]["sensors"]["imu"]["accelerometer"]["z"]
        .as_f64()
        .unwrap();
    assert_eq!(z, f64::from(-9.81f32));
}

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
            red: std::array::from_fn(|i| i as f32 / 8.0),
            green: [0.5; 8],
            blue: [0.0; 8],
        },
        right_eye: EyeLeds {
            red: [0.0; 8],
            green: [0.25; 8],
            blue: std::array::from_fn(|i| 1.0 - i as f32 / 8.0),
        },
        skull: std::array::from_fn(|i| (i % 2) as f32),
    }
}

fn actuator_samples() -> Vec<ActuatorMessage> {
    let mut bits = Bits(0xac7);
    vec![
        ActuatorMessage {
            position: Some(bits.joints()),
            stiffness: Some(bits.joints()),
            leds: Some(sample_leds()),
            sonar: Some([true, false]),
        },
        ActuatorMessage {
            position: Some(upright_sample().position),
            stiffness: Some(Joints::splat(0.8)),
            leds: None,
            sonar: None,
        },
        ActuatorMessage {
            leds: Some(sample_leds()),
            ..ActuatorMessage::default()
        },
        ActuatorMessage {
            sonar: Some([false, true]),
            ..ActuatorMessage::default()
        },
        ActuatorMessage::default(),
    ]
}

#[test]
fn actuator_bytes_match_the_python_reference_both_ways() {
    let samples = actuator_samples();
    let items: Vec<Value> = samples
        .iter()
        .map(|message| serde_json::to_value(message).unwrap())
        .collect();
    let python_bytes = reference("encode-actuator", &Value::Array(items));
    let mut ours_hex = Vec::new();
    for (message, python) in samples.iter().zip(&python_bytes) {
        let python = hex_to_bytes(python);
        let mut ours = Vec::new();
        encode_actuator_message(message, &mut ours);
        assert_eq!(ours, python, "encoding differs for {message:?}");
        assert_eq!(&decode_actuator_message(&python).unwrap(), message);
        ours_hex.push(Value::String(bytes_to_hex(&ours)));
    }
    assert_eq!(
        hex_to_bytes(&python_bytes[0]).len(),
        786,
        "the full 11-key message"
    );
    let decoded = reference("decode-actuator", &Value::Array(ours_hex));
    for (message, python) in samples.iter().zip(decoded) {
        let python_message: ActuatorMessage = serde_json::from_value(python).unwrap();
        assert_eq!(&python_message, message);
    }
}
