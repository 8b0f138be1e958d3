//! Reading LoLA's sensor stream as it really arrives: messages cut by their own MessagePack length (never by
//! a fixed size), resynchronised after malformed bytes, and merged into the previous reading so that a
//! missing key means "no new value" and an unknown key is counted and skipped.
//!
//! Real LoLA writes one 896-byte map every 12 ms, but a firmware update, a simulator or a broken write can
//! add a key, drop one or cut a frame short. A reader that assumes 896 bytes stays misaligned for good after
//! one such frame; [`FrameSplitter`] instead finds each message's end from its content and, after bytes
//! that do not decode, skips to the next place where a sensor map plausibly starts (a map header followed
//! by a known sensor key). It is pure and allocation-free after construction: the socket, the timeouts and
//! what to answer stay with the caller.

use crate::body::{BodySensors, RobotConfig};
use crate::joints::{JOINT_COUNT, Joints};
use crate::sensors::{Battery, Fsr, TorsoAngles, Vector3};

use super::error::{Location, LolaError};
use super::fields::{expect_array, expect_end, finite_array};
use super::reader::{Reader, complete_message_length};
use super::sensor::{SENSOR_KEYS, SENSOR_MESSAGE_SIZE};

/// How many bytes the splitter keeps at most: four frames. Older bytes are dropped as garbage, so a peer
/// that floods the socket cannot grow memory.
pub const SPLITTER_CAPACITY: usize = 4 * SENSOR_MESSAGE_SIZE;

/// What lies at the front of the splitter's buffer.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Piece {
    /// A complete MessagePack value of this many bytes that starts like a sensor message: decode
    /// `pending()[..length]`, then [`FrameSplitter::consume`] it, or [`FrameSplitter::resync`] if it does
    /// not decode.
    Message {
        /// Its length in bytes.
        length: usize,
    },
    /// This many bytes cannot start a sensor message: [`FrameSplitter::consume`] them and count them.
    Garbage {
        /// How many bytes to drop.
        length: usize,
    },
}

/// Cuts a byte stream into sensor messages. See the module documentation.
#[derive(Debug, Clone)]
pub struct FrameSplitter {
    buffer: Vec<u8>,
}

impl Default for FrameSplitter {
    fn default() -> Self {
        FrameSplitter {
            buffer: Vec::with_capacity(SPLITTER_CAPACITY),
        }
    }
}

impl FrameSplitter {
    /// An empty splitter.
    pub fn new() -> Self {
        Self::default()
    }

    /// Append bytes read from the socket. Returns how many of the oldest bytes had to be dropped to stay
    /// within [`SPLITTER_CAPACITY`] (0 unless the caller stopped splitting).
    pub fn push(&mut self, bytes: &[u8]) -> usize {
        let keep = bytes.len().min(SPLITTER_CAPACITY);
        let incoming = &bytes[bytes.len() - keep..];
        let overflow = (self.buffer.len() + incoming.len()).saturating_sub(SPLITTER_CAPACITY);
        self.buffer.drain(..overflow.min(self.buffer.len()));
        self.buffer.extend_from_slice(incoming);
        overflow + (bytes.len() - keep)
    }

    /// Bytes received and not yet consumed.
    pub fn pending(&self) -> &[u8] {
        &self.buffer
    }

    /// Drop everything pending (a new connection, or a partial frame that timed out). Returns the count.
    pub fn clear(&mut self) -> usize {
        let count = self.buffer.len();
        self.buffer.clear();
        count
    }

    /// Drop the first `length` pending bytes.
    pub fn consume(&mut self, length: usize) {
        self.buffer.drain(..length.min(self.buffer.len()));
    }

    /// The message at the front did not decode: drop bytes up to the next plausible start after its first
    /// byte (or all of them). Returns how many bytes were dropped.
    pub fn resync(&mut self) -> usize {
        let length = next_start(&self.buffer, 1).unwrap_or(self.buffer.len());
        self.consume(length);
        length
    }

    /// What is at the front of the buffer, or `None` if it holds only the beginning of a message (wait for
    /// more bytes).
    pub fn next_piece(&self) -> Option<Piece> {
        let bytes = self.buffer.as_slice();
        if bytes.is_empty() {
            return None;
        }
        match plausible_start(bytes) {
            Start::No => {
                let length = next_start(bytes, 1).unwrap_or(bytes.len());
                Some(Piece::Garbage { length })
            }
            Start::NeedMore => None,
            Start::Yes => match complete_message_length(bytes) {
                Ok(Some(length)) => Some(Piece::Message { length }),
                Ok(None) => {
                    // Incomplete: a frame cut short swallows the start of the next one. If a complete
                    // message starts further on, the front is a broken frame, not a slow one.
                    let mut from = 1;
                    while let Some(start) = next_start(bytes, from) {
                        if let Ok(Some(_)) = complete_message_length(&bytes[start..]) {
                            return Some(Piece::Garbage { length: start });
                        }
                        from = start + 1;
                    }
                    None
                }
                Err(_) => {
                    let length = next_start(bytes, 1).unwrap_or(bytes.len());
                    Some(Piece::Garbage { length })
                }
            },
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Start {
    Yes,
    No,
    NeedMore,
}

/// Whether `bytes` begins like a sensor message: a map header, then a string key that is a sensor key.
fn plausible_start(bytes: &[u8]) -> Start {
    let header = match bytes.first() {
        Some(0x80..=0x8f) => 1,
        Some(0xde) => 3,
        Some(0xdf) => 5,
        Some(_) => return Start::No,
        None => return Start::NeedMore,
    };
    let (length, text_start) = match bytes.get(header) {
        Some(&marker @ 0xa0..=0xbf) => (usize::from(marker & 0x1f), header + 1),
        Some(0xd9) => match bytes.get(header + 1) {
            Some(&length) => (usize::from(length), header + 2),
            None => return Start::NeedMore,
        },
        Some(_) => return Start::No,
        None => return Start::NeedMore,
    };
    match bytes.get(text_start..text_start + length) {
        Some(key) if SENSOR_KEYS.iter().any(|known| known.as_bytes() == key) => Start::Yes,
        Some(_) => Start::No,
        None if SENSOR_KEYS
            .iter()
            .any(|known| known.len() == length && known.as_bytes().starts_with(&bytes[text_start..])) =>
        {
            Start::NeedMore
        }
        None => Start::No,
    }
}

/// The first offset at or after `from` where a sensor message may start (or the start of one is cut off
/// by the end of the buffer).
fn next_start(bytes: &[u8], from: usize) -> Option<usize> {
    (from..bytes.len()).find(|&offset| plausible_start(&bytes[offset..]) != Start::No)
}

/// What merging one message changed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SensorUpdate {
    /// Keys the decoder does not know (skipped).
    pub unknown_keys: u32,
    /// Sensor keys that were absent: their previous values were kept.
    pub missing_keys: u32,
    /// The `RobotConfig` strings differed from the previous ones (and were stored).
    pub config_changed: bool,
}

/// Decode one sensor message (as cut by [`FrameSplitter`]) on top of the previous reading.
///
/// Any key order; any MessagePack number where LoLA sends float32, and any number for `Status` (rounded and
/// clamped to 0..=255); unknown keys skipped and counted; missing keys keep their previous values. All or
/// nothing: on error neither `sensors` nor `config` changes. Allocates only when the `RobotConfig` strings
/// change.
///
/// # Errors
/// Not a map, a key that is not a string, a repeated key, a known key with the wrong array length or a
/// non-numeric element, a non-finite number, a non-UTF-8 `RobotConfig` string, or trailing bytes.
pub fn merge_sensor_message(
    bytes: &[u8],
    sensors: &mut BodySensors,
    config: &mut RobotConfig,
) -> Result<SensorUpdate, LolaError> {
    let mut reader = Reader::new(bytes);
    let mut next = *sensors;
    let mut strings: Option<[&str; 4]> = None;
    let mut seen = 0u32;
    let mut update = SensorUpdate::default();
    let entries = reader.map_len(Location::TopLevel)?;
    for entry in 0..entries {
        let key = reader.string_bytes(Location::MapKey { entry })?;
        let Some(index) = SENSOR_KEYS.iter().position(|known| known.as_bytes() == key) else {
            update.unknown_keys += 1;
            reader.skip_value()?;
            continue;
        };
        let name = SENSOR_KEYS[index];
        let bit = 1u32 << index;
        if seen & bit != 0 {
            return Err(LolaError::DuplicateKey { key: name });
        }
        seen |= bit;
        if name == "RobotConfig" {
            strings = Some(robot_config_strings(&mut reader)?);
        } else {
            read_into(&mut reader, name, &mut next)?;
        }
    }
    expect_end(&reader)?;
    update.missing_keys = SENSOR_KEYS.len() as u32 - seen.count_ones();
    *sensors = next;
    if let Some(strings) = strings {
        let fields = [
            &mut config.body_id,
            &mut config.body_version,
            &mut config.head_id,
            &mut config.head_version,
        ];
        for (field, text) in fields.into_iter().zip(strings) {
            if field.as_str() != text {
                field.clear();
                field.push_str(text);
                update.config_changed = true;
            }
        }
    }
    Ok(update)
}

fn read_into(reader: &mut Reader<'_>, key: &'static str, sensors: &mut BodySensors) -> Result<(), LolaError> {
    match key {
        "Stiffness" => sensors.stiffness = Joints::from_lola_array(numbers(reader, key)?),
        "Position" => sensors.position = Joints::from_lola_array(numbers(reader, key)?),
        "Temperature" => sensors.temperature = Joints::from_lola_array(numbers(reader, key)?),
        "Current" => sensors.current = Joints::from_lola_array(numbers(reader, key)?),
        "Battery" => {
            let [charge, status, current, temperature] = numbers(reader, key)?;
            sensors.battery = Battery {
                charge,
                status,
                current,
                temperature,
            };
        }
        "Accelerometer" => {
            let [x, y, z] = numbers(reader, key)?;
            sensors.imu.accelerometer = Vector3::new(x, y, z);
        }
        "Gyroscope" => {
            let [x, y, z] = numbers(reader, key)?;
            sensors.imu.gyroscope = Vector3::new(x, y, z);
        }
        "Angles" => {
            let [roll, pitch] = numbers(reader, key)?;
            sensors.imu.angles = TorsoAngles { roll, pitch };
        }
        "Sonar" => sensors.sonar = numbers(reader, key)?,
        "FSR" => sensors.fsr = Fsr::from_array(numbers(reader, key)?),
        "Touch" => sensors.touch = numbers(reader, key)?,
        "Status" => {
            let values: [f32; JOINT_COUNT] = numbers(reader, key)?;
            // Statuses are small integers; a client that reads them as floats (some do) must not be
            // refused, and no value can be out of the u8 range after clamping.
            sensors.status =
                Joints::from_lola_array(values.map(|value| value.round().clamp(0.0, 255.0) as u8));
        }
        _ => reader.skip_value()?,
    }
    Ok(())
}

/// An array of exactly `N` finite numbers of any MessagePack numeric type, narrowed to f32.
fn numbers<const N: usize>(reader: &mut Reader<'_>, key: &'static str) -> Result<[f32; N], LolaError> {
    finite_array(reader, key, Reader::number)
}

fn robot_config_strings<'a>(reader: &mut Reader<'a>) -> Result<[&'a str; 4], LolaError> {
    let key = "RobotConfig";
    expect_array(reader, key, 4)?;
    let mut strings = [""; 4];
    for (index, slot) in strings.iter_mut().enumerate() {
        *slot = reader.string(Location::Element { key, index })?;
    }
    Ok(strings)
}

#[cfg(test)]
mod tests;
