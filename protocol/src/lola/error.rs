//! The one error type of the LoLA codec. Every message names the key, the array index or the byte offset
//! involved, so a malformed frame in a log says exactly what was wrong with it.

use std::fmt;

use thiserror::Error;

/// Where in a MessagePack message a problem was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Location {
    /// The header of the top-level map.
    TopLevel,
    /// The key of the map entry with this position (0 = first entry).
    MapKey {
        /// Position of the entry in the map.
        entry: usize,
    },
    /// The value (or the array header) of a known key.
    Value {
        /// The LoLA key.
        key: &'static str,
    },
    /// One element of a known key's array.
    Element {
        /// The LoLA key.
        key: &'static str,
        /// Index within the key's array.
        index: usize,
    },
    /// Somewhere inside the value of a key the decoder does not use and skips.
    SkippedValue,
}

impl fmt::Display for Location {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::TopLevel => write!(formatter, "the top-level map header"),
            Location::MapKey { entry } => write!(formatter, "the key of map entry {entry}"),
            Location::Value { key } => write!(formatter, "the value of `{key}`"),
            Location::Element { key, index } => write!(formatter, "`{key}`[{index}]"),
            Location::SkippedValue => write!(formatter, "the value of an unknown key"),
        }
    }
}

/// Why a LoLA message could not be decoded or encoded.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LolaError {
    /// A sensor message that is not exactly [`super::SENSOR_MESSAGE_SIZE`] bytes long.
    #[error("LoLA sensor message is {actual} bytes long, but LoLA always sends exactly {expected}")]
    WrongSize {
        /// The only valid size.
        expected: usize,
        /// The size received.
        actual: usize,
    },
    /// The bytes ended in the middle of a value.
    #[error("LoLA message is truncated: it ends at byte {offset} while reading {location}")]
    Truncated {
        /// What was being read.
        location: Location,
        /// Length of the input.
        offset: usize,
    },
    /// A MessagePack marker of the wrong type.
    #[error("LoLA message byte {offset}: expected {expected} for {location}, found marker 0x{marker:02x}")]
    UnexpectedMarker {
        /// What was being read.
        location: Location,
        /// What the codec accepts there.
        expected: &'static str,
        /// The marker byte found.
        marker: u8,
        /// Offset of the marker.
        offset: usize,
    },
    /// A string (a key or a `RobotConfig` entry) that is not UTF-8.
    #[error("LoLA message byte {offset}: {location} is not valid UTF-8")]
    NotUtf8 {
        /// What was being read.
        location: Location,
        /// Offset of the string's first byte.
        offset: usize,
    },
    /// A key the sensor message must carry is absent.
    #[error("LoLA sensor message has no `{key}` key")]
    MissingKey {
        /// The missing key.
        key: &'static str,
    },
    /// A key that appears twice in one message.
    #[error("LoLA message carries the key `{key}` twice")]
    DuplicateKey {
        /// The repeated key.
        key: &'static str,
    },
    /// A key an actuator message may not carry (usually a misspelling).
    #[error("LoLA actuator message carries the unknown key `{key}`")]
    UnknownKey {
        /// The key, with invalid UTF-8 replaced.
        key: String,
    },
    /// An array with the wrong number of elements.
    #[error("LoLA key `{key}` has {actual} elements, expected {expected}")]
    WrongArrayLength {
        /// The LoLA key.
        key: &'static str,
        /// Required length.
        expected: usize,
        /// Length found.
        actual: usize,
    },
    /// NaN, infinity, or a float64 too large for float32.
    #[error("LoLA key `{key}`[{index}] is {value}, not a finite float32")]
    NonFinite {
        /// The LoLA key.
        key: &'static str,
        /// Index within the key's array.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// A joint status too large for the positive fixint LoLA uses.
    #[error("LoLA `Status`[{index}] is {value}, but a status is a positive fixint (0..=127)")]
    StatusTooLarge {
        /// Joint index in LoLA order.
        index: usize,
        /// The status value.
        value: u8,
    },
    /// Bytes left after the top-level map.
    #[error("LoLA message has {count} trailing bytes after the map, starting at byte {offset}")]
    TrailingBytes {
        /// Offset of the first trailing byte.
        offset: usize,
        /// How many bytes follow the map.
        count: usize,
    },
    /// `RobotConfig` strings whose encoded size would not make the sensor message exactly 896 bytes.
    #[error(
        "RobotConfig strings encode to {encoded} bytes (body ID {body_id} bytes, body version \
         {body_version}, head ID {head_id}, head version {head_version}), but an 896-byte sensor message \
         leaves exactly {required} bytes for them; lola::canonical_robot_config pads or truncates the IDs"
    )]
    RobotConfigWidth {
        /// Encoded size of the four strings with their headers.
        encoded: usize,
        /// The only size that gives an 896-byte message.
        required: usize,
        /// Body ID length in bytes.
        body_id: usize,
        /// Body version length in bytes.
        body_version: usize,
        /// Head ID length in bytes.
        head_id: usize,
        /// Head version length in bytes.
        head_version: usize,
    },
}
