//! Typed LoLA values on top of the raw reader: fixed-length arrays of finite float32s, of booleans and of
//! statuses, with the length and finiteness checks that name the key and index, and the duplicate-key
//! guard shared by the sensor and actuator decoders.

use super::error::{Location, LolaError};
use super::reader::Reader;

/// Read an array header and check it holds exactly `expected` elements.
pub(crate) fn expect_array(
    reader: &mut Reader<'_>,
    key: &'static str,
    expected: usize,
) -> Result<(), LolaError> {
    let actual = reader.array_len(Location::Value { key })?;
    if actual == expected {
        Ok(())
    } else {
        Err(LolaError::WrongArrayLength {
            key,
            expected,
            actual,
        })
    }
}

/// An array of exactly `N` finite numbers (float32, or float64 that fits a float32).
pub(crate) fn floats<const N: usize>(
    reader: &mut Reader<'_>,
    key: &'static str,
) -> Result<[f32; N], LolaError> {
    finite_array(reader, key, Reader::float)
}

/// An array of exactly `N` finite values read by `read` (strict floats, or any numeric type), narrowed
/// to f32.
pub(crate) fn finite_array<'a, const N: usize>(
    reader: &mut Reader<'a>,
    key: &'static str,
    read: fn(&mut Reader<'a>, Location) -> Result<f64, LolaError>,
) -> Result<[f32; N], LolaError> {
    expect_array(reader, key, N)?;
    let mut values = [0.0f32; N];
    for (index, slot) in values.iter_mut().enumerate() {
        let value = read(reader, Location::Element { key, index })?;
        // Narrowing turns a float64 beyond the float32 range into infinity, which is then rejected too.
        let narrowed = value as f32;
        if !narrowed.is_finite() {
            return Err(LolaError::NonFinite { key, index, value });
        }
        *slot = narrowed;
    }
    Ok(values)
}

/// An array of exactly `N` booleans.
pub(crate) fn booleans<const N: usize>(
    reader: &mut Reader<'_>,
    key: &'static str,
) -> Result<[bool; N], LolaError> {
    expect_array(reader, key, N)?;
    let mut values = [false; N];
    for (index, slot) in values.iter_mut().enumerate() {
        *slot = reader.boolean(Location::Element { key, index })?;
    }
    Ok(values)
}

/// An array of exactly `N` positive fixints.
pub(crate) fn fixints<const N: usize>(
    reader: &mut Reader<'_>,
    key: &'static str,
) -> Result<[u8; N], LolaError> {
    expect_array(reader, key, N)?;
    let mut values = [0u8; N];
    for (index, slot) in values.iter_mut().enumerate() {
        *slot = reader.positive_fixint(Location::Element { key, index })?;
    }
    Ok(values)
}

/// Store a key's value, refusing a key that was already seen in this message.
pub(crate) fn store<T>(
    slot: &mut Option<T>,
    key: &'static str,
    read: impl FnOnce() -> Result<T, LolaError>,
) -> Result<(), LolaError> {
    if slot.is_some() {
        return Err(LolaError::DuplicateKey { key });
    }
    *slot = Some(read()?);
    Ok(())
}

/// The value of a key the message must carry.
pub(crate) fn required<T>(slot: Option<T>, key: &'static str) -> Result<T, LolaError> {
    slot.ok_or(LolaError::MissingKey { key })
}

/// Refuse bytes after the top-level map.
pub(crate) fn expect_end(reader: &Reader<'_>) -> Result<(), LolaError> {
    match reader.remaining() {
        0 => Ok(()),
        count => Err(LolaError::TrailingBytes {
            offset: reader.offset(),
            count,
        }),
    }
}

/// The first non-finite value among `(key, values)` groups, as the error naming it.
pub(crate) fn check_finite(groups: &[(&'static str, &[f32])]) -> Result<(), LolaError> {
    for (key, values) in groups {
        if let Some((index, value)) = values.iter().enumerate().find(|(_, value)| !value.is_finite()) {
            return Err(LolaError::NonFinite {
                key,
                index,
                value: f64::from(*value),
            });
        }
    }
    Ok(())
}
