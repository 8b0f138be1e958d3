//! The LoLA sensor message (robot → client): decoding the 896-byte MessagePack map into [`BodySensors`] and
//! [`RobotConfig`], and encoding it byte-stable for simulators that serve LoLA.
//!
//! Values keep LoLA's units and signs: the accelerometer's Z is about −9.81 m/s² when the robot stands
//! upright, and nothing is negated here. Battery is read as [charge, status, current, temperature].

use crate::body::{BodySensors, RobotConfig};
use crate::joints::{JOINT_COUNT, Joints};
use crate::sensors::{Battery, Fsr, Imu, TorsoAngles, Vector3};

use super::error::{Location, LolaError};
use super::fields::{check_finite, expect_array, expect_end, fixints, floats, required, store};
use super::reader::Reader;
use super::writer::{self, Sink, SliceSink};

/// Size of every LoLA sensor message, in bytes.
pub const SENSOR_MESSAGE_SIZE: usize = 896;

/// The sensor keys in the order LoLA sends them (and [`encode_sensor_message`] writes them).
pub const SENSOR_KEYS: [&str; 13] = [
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

/// Bytes an 896-byte message leaves for the four `RobotConfig` strings, headers included: everything else
/// (map header, keys, arrays, the `RobotConfig` array header) takes 842.
pub const ROBOT_CONFIG_STRING_BYTES: usize = 54;

/// Width of the body and head IDs that [`canonical_robot_config`] produces, in bytes.
pub const CANONICAL_ID_LENGTH: usize = 20;

/// Width of the body and head versions that [`canonical_robot_config`] produces, in bytes ("6.0.0").
pub const CANONICAL_VERSION_LENGTH: usize = 5;

/// Decode one LoLA sensor message.
///
/// Keys may come in any order and keys the station does not use are skipped; every key in
/// [`SENSOR_KEYS`] is required, exactly once.
///
/// # Errors
/// A size other than [`SENSOR_MESSAGE_SIZE`], a missing or repeated key, a wrong array length or marker,
/// NaN or infinity (naming key and index), a non-UTF-8 `RobotConfig` string, or trailing bytes.
pub fn decode_sensor_message(bytes: &[u8]) -> Result<(BodySensors, RobotConfig), LolaError> {
    if bytes.len() != SENSOR_MESSAGE_SIZE {
        return Err(LolaError::WrongSize {
            expected: SENSOR_MESSAGE_SIZE,
            actual: bytes.len(),
        });
    }
    let mut reader = Reader::new(bytes);
    let mut fields = SensorFields::default();
    let entries = reader.map_len(Location::TopLevel)?;
    for entry in 0..entries {
        let key = reader.string_bytes(Location::MapKey { entry })?;
        fields.read_value(key, &mut reader)?;
    }
    expect_end(&reader)?;
    fields.finish()
}

/// Every sensor key's value, as far as read.
#[derive(Default)]
struct SensorFields {
    stiffness: Option<[f32; JOINT_COUNT]>,
    position: Option<[f32; JOINT_COUNT]>,
    temperature: Option<[f32; JOINT_COUNT]>,
    current: Option<[f32; JOINT_COUNT]>,
    battery: Option<[f32; 4]>,
    accelerometer: Option<[f32; 3]>,
    gyroscope: Option<[f32; 3]>,
    angles: Option<[f32; 2]>,
    sonar: Option<[f32; 2]>,
    fsr: Option<[f32; 8]>,
    touch: Option<[f32; 14]>,
    status: Option<[u8; JOINT_COUNT]>,
    robot_config: Option<RobotConfig>,
}

impl SensorFields {
    fn read_value(&mut self, key: &[u8], reader: &mut Reader<'_>) -> Result<(), LolaError> {
        match key {
            b"Stiffness" => store(&mut self.stiffness, "Stiffness", || floats(reader, "Stiffness")),
            b"Position" => store(&mut self.position, "Position", || floats(reader, "Position")),
            b"Temperature" => store(&mut self.temperature, "Temperature", || {
                floats(reader, "Temperature")
            }),
            b"Current" => store(&mut self.current, "Current", || floats(reader, "Current")),
            b"Battery" => store(&mut self.battery, "Battery", || floats(reader, "Battery")),
            b"Accelerometer" => store(&mut self.accelerometer, "Accelerometer", || {
                floats(reader, "Accelerometer")
            }),
            b"Gyroscope" => store(&mut self.gyroscope, "Gyroscope", || floats(reader, "Gyroscope")),
            b"Angles" => store(&mut self.angles, "Angles", || floats(reader, "Angles")),
            b"Sonar" => store(&mut self.sonar, "Sonar", || floats(reader, "Sonar")),
            b"FSR" => store(&mut self.fsr, "FSR", || floats(reader, "FSR")),
            b"Touch" => store(&mut self.touch, "Touch", || floats(reader, "Touch")),
            b"Status" => store(&mut self.status, "Status", || fixints(reader, "Status")),
            b"RobotConfig" => store(&mut self.robot_config, "RobotConfig", || robot_config(reader)),
            // Newer firmware may add keys; a client that ignores them keeps working.
            _ => reader.skip_value(),
        }
    }

    fn finish(self) -> Result<(BodySensors, RobotConfig), LolaError> {
        let accelerometer = required(self.accelerometer, "Accelerometer")?;
        let gyroscope = required(self.gyroscope, "Gyroscope")?;
        let angles = required(self.angles, "Angles")?;
        let battery = required(self.battery, "Battery")?;
        let sensors = BodySensors {
            imu: Imu {
                accelerometer: Vector3::new(accelerometer[0], accelerometer[1], accelerometer[2]),
                gyroscope: Vector3::new(gyroscope[0], gyroscope[1], gyroscope[2]),
                angles: TorsoAngles {
                    roll: angles[0],
                    pitch: angles[1],
                },
            },
            position: Joints::from_lola_array(required(self.position, "Position")?),
            stiffness: Joints::from_lola_array(required(self.stiffness, "Stiffness")?),
            current: Joints::from_lola_array(required(self.current, "Current")?),
            temperature: Joints::from_lola_array(required(self.temperature, "Temperature")?),
            status: Joints::from_lola_array(required(self.status, "Status")?),
            fsr: Fsr::from_array(required(self.fsr, "FSR")?),
            battery: Battery {
                charge: battery[0],
                status: battery[1],
                current: battery[2],
                temperature: battery[3],
            },
            touch: required(self.touch, "Touch")?,
            sonar: required(self.sonar, "Sonar")?,
        };
        Ok((sensors, required(self.robot_config, "RobotConfig")?))
    }
}

fn robot_config(reader: &mut Reader<'_>) -> Result<RobotConfig, LolaError> {
    let key = "RobotConfig";
    expect_array(reader, key, 4)?;
    let mut read = |index| reader.string(Location::Element { key, index }).map(str::to_owned);
    Ok(RobotConfig {
        body_id: read(0)?,
        body_version: read(1)?,
        head_id: read(2)?,
        head_version: read(3)?,
    })
}

/// Encode one sensor message exactly as LoLA lays it out: the keys in [`SENSOR_KEYS`] order, every number
/// a float32, every status a positive fixint, 896 bytes whatever the values.
///
/// # Errors
/// `RobotConfig` strings that do not encode to exactly [`ROBOT_CONFIG_STRING_BYTES`] (see
/// [`canonical_robot_config`]), a non-finite value (naming key and index) or a status above 127.
pub fn encode_sensor_message(
    sensors: &BodySensors,
    config: &RobotConfig,
) -> Result<[u8; SENSOR_MESSAGE_SIZE], LolaError> {
    check_robot_config_width(config)?;
    let imu = &sensors.imu;
    let battery = &sensors.battery;
    let groups: [(&'static str, &[f32]); 11] = [
        ("Stiffness", &sensors.stiffness.to_lola_array()),
        ("Position", &sensors.position.to_lola_array()),
        ("Temperature", &sensors.temperature.to_lola_array()),
        ("Current", &sensors.current.to_lola_array()),
        (
            "Battery",
            &[
                battery.charge,
                battery.status,
                battery.current,
                battery.temperature,
            ],
        ),
        ("Accelerometer", &imu.accelerometer.to_array()),
        ("Gyroscope", &imu.gyroscope.to_array()),
        ("Angles", &[imu.angles.roll, imu.angles.pitch]),
        ("Sonar", &sensors.sonar),
        ("FSR", &sensors.fsr.to_array()),
        ("Touch", &sensors.touch),
    ];
    check_finite(&groups)?;
    let status = sensors.status.to_lola_array();
    if let Some((index, value)) = status.iter().enumerate().find(|(_, value)| **value > 0x7f) {
        return Err(LolaError::StatusTooLarge { index, value: *value });
    }

    let mut buffer = [0u8; SENSOR_MESSAGE_SIZE];
    let mut sink = SliceSink::new(&mut buffer);
    writer::map_header(&mut sink, SENSOR_KEYS.len());
    for (key, values) in groups {
        writer::float32_entry(&mut sink, key, values);
    }
    writer::string(&mut sink, "Status");
    writer::array_header(&mut sink, JOINT_COUNT);
    sink.put(&status);
    writer::string(&mut sink, "RobotConfig");
    writer::array_header(&mut sink, 4);
    for text in [
        &config.body_id,
        &config.body_version,
        &config.head_id,
        &config.head_version,
    ] {
        writer::string(&mut sink, text);
    }
    if sink.overflowed() || sink.length() != SENSOR_MESSAGE_SIZE {
        // Unreachable while the layout above and ROBOT_CONFIG_STRING_BYTES agree; reported, not panicked.
        return Err(LolaError::WrongSize {
            expected: SENSOR_MESSAGE_SIZE,
            actual: sink.length(),
        });
    }
    Ok(buffer)
}

/// Check that `config`'s strings fit the 896-byte message exactly.
///
/// # Errors
/// [`LolaError::RobotConfigWidth`] with every string's length.
pub fn check_robot_config_width(config: &RobotConfig) -> Result<(), LolaError> {
    let lengths = [
        config.body_id.len(),
        config.body_version.len(),
        config.head_id.len(),
        config.head_version.len(),
    ];
    let encoded: usize = lengths.iter().map(|length| writer::string_size(*length)).sum();
    if encoded == ROBOT_CONFIG_STRING_BYTES {
        Ok(())
    } else {
        Err(LolaError::RobotConfigWidth {
            encoded,
            required: ROBOT_CONFIG_STRING_BYTES,
            body_id: lengths[0],
            body_version: lengths[1],
            head_id: lengths[2],
            head_version: lengths[3],
        })
    }
}

/// `config` with the IDs padded (with spaces) or truncated to [`CANONICAL_ID_LENGTH`] bytes and the
/// versions to [`CANONICAL_VERSION_LENGTH`], so it always encodes: for simulators, whose names are free.
pub fn canonical_robot_config(config: &RobotConfig) -> RobotConfig {
    RobotConfig {
        body_id: fit(&config.body_id, CANONICAL_ID_LENGTH),
        body_version: fit(&config.body_version, CANONICAL_VERSION_LENGTH),
        head_id: fit(&config.head_id, CANONICAL_ID_LENGTH),
        head_version: fit(&config.head_version, CANONICAL_VERSION_LENGTH),
    }
}

/// The configuration a simulator reports: recognisably not a real robot, already canonical.
pub fn simulator_robot_config() -> RobotConfig {
    RobotConfig {
        body_id: "SIMULATOR-BODY-00001".to_owned(),
        body_version: "6.0.0".to_owned(),
        head_id: "SIMULATOR-HEAD-00001".to_owned(),
        head_version: "6.0.0".to_owned(),
    }
}

/// `text` cut at a character boundary to at most `width` bytes, then padded with spaces to exactly `width`.
fn fit(text: &str, width: usize) -> String {
    let mut end = width.min(text.len());
    while !text.is_char_boundary(end) {
        end -= 1;
    }
    let mut fitted = String::with_capacity(width);
    fitted.push_str(text.get(..end).unwrap_or_default());
    while fitted.len() < width {
        fitted.push(' ');
    }
    fitted
}
