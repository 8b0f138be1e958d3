//! A hand assembler for MessagePack test messages: literal markers, no shared code with the codec, and a
//! record of where every float payload sits so byte-stability tests know which bytes may change.

use crate::body::{BodySensors, RobotConfig};
use crate::joints::Joints;
use crate::sensors::{Battery, Fsr, Imu, TorsoAngles, Vector3};

/// Bytes under construction.
#[derive(Default)]
pub(super) struct Hand {
    pub bytes: Vec<u8>,
    /// Offsets of the 4 payload bytes of every float32.
    pub float_payloads: Vec<usize>,
}

impl Hand {
    pub fn raw(&mut self, bytes: &[u8]) -> &mut Self {
        self.bytes.extend_from_slice(bytes);
        self
    }

    pub fn fixmap(&mut self, entries: u8) -> &mut Self {
        assert!(entries < 16);
        self.raw(&[0x80 | entries])
    }

    pub fn fixstr(&mut self, text: &str) -> &mut Self {
        assert!(text.len() < 32);
        self.raw(&[0xa0 | text.len() as u8]);
        self.raw(text.as_bytes())
    }

    pub fn array_header(&mut self, length: usize) -> &mut Self {
        if length < 16 {
            self.raw(&[0x90 | length as u8])
        } else {
            self.raw(&[0xdc, 0, length as u8])
        }
    }

    pub fn floats(&mut self, values: &[f32]) -> &mut Self {
        self.array_header(values.len());
        for value in values {
            self.raw(&[0xca]);
            let start = self.bytes.len();
            self.float_payloads.extend(start..start + 4);
            self.raw(&value.to_bits().to_be_bytes());
        }
        self
    }

    pub fn fixints(&mut self, values: &[u8]) -> &mut Self {
        self.array_header(values.len());
        self.raw(values)
    }

    pub fn booleans(&mut self, values: &[bool]) -> &mut Self {
        self.array_header(values.len());
        for value in values {
            self.raw(&[if *value { 0xc3 } else { 0xc2 }]);
        }
        self
    }

    pub fn strings(&mut self, values: &[&str]) -> &mut Self {
        self.array_header(values.len());
        for value in values {
            self.fixstr(value);
        }
        self
    }
}

/// The sample sensor values as the raw LoLA arrays, keyed like the wire.
pub(super) struct SampleArrays {
    pub stiffness: [f32; 25],
    pub position: [f32; 25],
    pub temperature: [f32; 25],
    pub current: [f32; 25],
    pub battery: [f32; 4],
    pub accelerometer: [f32; 3],
    pub gyroscope: [f32; 3],
    pub angles: [f32; 2],
    pub sonar: [f32; 2],
    pub fsr: [f32; 8],
    pub touch: [f32; 14],
    pub status: [u8; 25],
    pub config: [&'static str; 4],
}

/// Distinct values everywhere, so a swapped index or key shows up.
pub(super) fn sample_arrays() -> SampleArrays {
    SampleArrays {
        stiffness: std::array::from_fn(|i| 1.0 - i as f32 / 32.0),
        position: std::array::from_fn(|i| -1.0 + i as f32 * 0.08),
        temperature: std::array::from_fn(|i| 30.0 + i as f32),
        current: std::array::from_fn(|i| 0.01 * i as f32),
        battery: [0.87, 3.0, -1.25, 35.5],
        // Upright NAO: LoLA reports the specific force with Z pointing down, about -9.81.
        accelerometer: [0.12, -0.34, -9.81],
        gyroscope: [0.01, -0.02, 0.03],
        angles: [0.05, -0.07],
        sonar: [0.5, 2.55],
        fsr: [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8],
        touch: [
            1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0,
        ],
        status: std::array::from_fn(|i| (i % 4) as u8),
        config: ["P0000074A05S94800013", "6.0.0", "20411S0000000000001Z", "6.0.0"],
    }
}

/// The sample as the typed values the decoder must produce.
pub(super) fn sample_typed() -> (BodySensors, RobotConfig) {
    let a = sample_arrays();
    let sensors = BodySensors {
        imu: Imu {
            accelerometer: Vector3::new(0.12, -0.34, -9.81),
            gyroscope: Vector3::new(0.01, -0.02, 0.03),
            angles: TorsoAngles {
                roll: 0.05,
                pitch: -0.07,
            },
        },
        position: Joints::from_lola_array(a.position),
        stiffness: Joints::from_lola_array(a.stiffness),
        current: Joints::from_lola_array(a.current),
        temperature: Joints::from_lola_array(a.temperature),
        status: Joints::from_lola_array(a.status),
        fsr: Fsr::from_array(a.fsr),
        battery: Battery {
            charge: 0.87,
            status: 3.0,
            current: -1.25,
            temperature: 35.5,
        },
        touch: a.touch,
        sonar: a.sonar,
    };
    let config = RobotConfig {
        body_id: a.config[0].to_owned(),
        body_version: a.config[1].to_owned(),
        head_id: a.config[2].to_owned(),
        head_version: a.config[3].to_owned(),
    };
    (sensors, config)
}

/// One sensor key and its value, hand-assembled.
pub(super) fn sensor_entry(hand: &mut Hand, key: &str, a: &SampleArrays) {
    hand.fixstr(key);
    match key {
        "Stiffness" => hand.floats(&a.stiffness),
        "Position" => hand.floats(&a.position),
        "Temperature" => hand.floats(&a.temperature),
        "Current" => hand.floats(&a.current),
        "Battery" => hand.floats(&a.battery),
        "Accelerometer" => hand.floats(&a.accelerometer),
        "Gyroscope" => hand.floats(&a.gyroscope),
        "Angles" => hand.floats(&a.angles),
        "Sonar" => hand.floats(&a.sonar),
        "FSR" => hand.floats(&a.fsr),
        "Touch" => hand.floats(&a.touch),
        "Status" => hand.fixints(&a.status),
        "RobotConfig" => hand.strings(&a.config),
        other => panic!("no sample for key {other}"),
    };
}

/// The LoLA key order, spelled out here rather than taken from the codec.
pub(super) const LOLA_ORDER: [&str; 13] = [
    "Stiffness",
    "Position",
    "Temperature",
    "Current",
    "Battery",
    "Accelerometer",
    "Gyroscope",
    "Angles",
    "Sonar",
    "FSR",
    "Touch",
    "Status",
    "RobotConfig",
];

/// A whole sensor message with the keys in `order`.
pub(super) fn sensor_message(order: &[&str], a: &SampleArrays) -> Hand {
    let mut hand = Hand::default();
    hand.fixmap(order.len() as u8);
    for key in order {
        sensor_entry(&mut hand, key, a);
    }
    hand
}
