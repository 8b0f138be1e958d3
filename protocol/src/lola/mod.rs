//! The LoLA MessagePack codec: the 896-byte sensor message and the actuator message.
//!
//! LoLA is the NAO V6's low-level interface: a Unix stream socket on which the robot writes one sensor
//! message every 12 ms and the client answers with one actuator message. Both are MessagePack maps with
//! string keys and float32 numbers. This module is a small hand-written reader and writer for exactly that
//! subset: no I/O, no MessagePack crate, no allocation on the hot paths except the four `RobotConfig`
//! strings. Decoding never panics on any input; see `docs/lola.md` for the format, the byte budget and
//! what has been verified only against reference documentation rather than a real robot.
//!
//! ```
//! use protocol::lola::{decode_sensor_message, encode_sensor_message, simulator_robot_config};
//! use protocol::BodySensors;
//!
//! let mut sensors = BodySensors::default();
//! sensors.imu.accelerometer.z = -9.81; // LoLA's sign: Z points down when upright.
//! let bytes = encode_sensor_message(&sensors, &simulator_robot_config())?;
//! assert_eq!(bytes.len(), protocol::lola::SENSOR_MESSAGE_SIZE);
//! let (decoded, config) = decode_sensor_message(&bytes)?;
//! assert_eq!(decoded, sensors);
//! assert_eq!(config, simulator_robot_config());
//! # Ok::<(), protocol::lola::LolaError>(())
//! ```

mod actuator;
mod error;
mod fields;
mod reader;
mod sensor;
mod stream;
mod writer;

#[cfg(test)]
mod tests;

pub use actuator::{
    ACTUATOR_KEYS, ActuatorMessage, EyeLeds, FULL_ACTUATOR_MESSAGE_SIZE, Leds, Rgb, decode_actuator_message,
    encode_actuator_message,
};
pub use error::{Location, LolaError};
pub use reader::complete_message_length;
pub use sensor::{
    CANONICAL_ID_LENGTH, CANONICAL_VERSION_LENGTH, ROBOT_CONFIG_STRING_BYTES, SENSOR_KEYS,
    SENSOR_MESSAGE_SIZE, canonical_robot_config, check_robot_config_width, decode_sensor_message,
    encode_sensor_message, simulator_robot_config,
};
pub use stream::{FrameSplitter, Piece, SPLITTER_CAPACITY, SensorUpdate, merge_sensor_message};
