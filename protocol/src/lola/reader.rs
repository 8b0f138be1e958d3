//! A minimal, allocation-free MessagePack reader over a byte slice: just the subset LoLA uses (maps, arrays,
//! strings, float32/float64, positive fixints, booleans), plus a skipper for any value so unknown keys can
//! be stepped over. Every read is bounds-checked and reports a [`LolaError`]; nothing here can panic.

use super::error::{Location, LolaError};

/// A cursor over one MessagePack message.
#[derive(Debug, Clone)]
pub(crate) struct Reader<'a> {
    bytes: &'a [u8],
    offset: usize,
}

impl<'a> Reader<'a> {
    /// Start reading at the first byte.
    pub(crate) fn new(bytes: &'a [u8]) -> Self {
        Reader { bytes, offset: 0 }
    }

    /// Offset of the next byte to read.
    pub(crate) fn offset(&self) -> usize {
        self.offset
    }

    /// Bytes not yet read.
    pub(crate) fn remaining(&self) -> usize {
        self.bytes.len().saturating_sub(self.offset)
    }

    fn truncated(&self, location: Location) -> LolaError {
        LolaError::Truncated {
            location,
            offset: self.bytes.len(),
        }
    }

    fn take(&mut self, count: usize, location: Location) -> Result<&'a [u8], LolaError> {
        let end = self.offset.checked_add(count).ok_or(self.truncated(location))?;
        let slice = self.bytes.get(self.offset..end).ok_or(self.truncated(location))?;
        self.offset = end;
        Ok(slice)
    }

    fn byte(&mut self, location: Location) -> Result<u8, LolaError> {
        let [byte] = self.take_array::<1>(location)?;
        Ok(byte)
    }

    fn take_array<const N: usize>(&mut self, location: Location) -> Result<[u8; N], LolaError> {
        let slice = self.take(N, location)?;
        let mut array = [0; N];
        array.copy_from_slice(slice);
        Ok(array)
    }

    fn unexpected(&self, location: Location, expected: &'static str, marker: u8) -> LolaError {
        LolaError::UnexpectedMarker {
            location,
            expected,
            marker,
            offset: self.offset.saturating_sub(1),
        }
    }

    /// A map header (fixmap, map16, map32): the number of entries.
    pub(crate) fn map_len(&mut self, location: Location) -> Result<usize, LolaError> {
        match self.byte(location)? {
            marker @ 0x80..=0x8f => Ok(usize::from(marker & 0x0f)),
            0xde => Ok(usize::from(u16::from_be_bytes(self.take_array(location)?))),
            0xdf => Ok(u32::from_be_bytes(self.take_array(location)?) as usize),
            marker => Err(self.unexpected(location, "a map", marker)),
        }
    }

    /// An array header (fixarray, array16, array32): the number of elements.
    pub(crate) fn array_len(&mut self, location: Location) -> Result<usize, LolaError> {
        match self.byte(location)? {
            marker @ 0x90..=0x9f => Ok(usize::from(marker & 0x0f)),
            0xdc => Ok(usize::from(u16::from_be_bytes(self.take_array(location)?))),
            0xdd => Ok(u32::from_be_bytes(self.take_array(location)?) as usize),
            marker => Err(self.unexpected(location, "an array", marker)),
        }
    }

    /// The raw bytes of a string (fixstr, str8, str16, str32), not yet checked for UTF-8.
    pub(crate) fn string_bytes(&mut self, location: Location) -> Result<&'a [u8], LolaError> {
        let length = match self.byte(location)? {
            marker @ 0xa0..=0xbf => usize::from(marker & 0x1f),
            0xd9 => usize::from(self.byte(location)?),
            0xda => usize::from(u16::from_be_bytes(self.take_array(location)?)),
            0xdb => u32::from_be_bytes(self.take_array(location)?) as usize,
            marker => return Err(self.unexpected(location, "a string", marker)),
        };
        self.take(length, location)
    }

    /// A UTF-8 string.
    pub(crate) fn string(&mut self, location: Location) -> Result<&'a str, LolaError> {
        let start = self.offset;
        let bytes = self.string_bytes(location)?;
        std::str::from_utf8(bytes).map_err(|_| LolaError::NotUtf8 {
            location,
            offset: start,
        })
    }

    /// A float32 (or float64, which some encoders produce), widened to f64 so the caller can report the
    /// exact value it rejects.
    pub(crate) fn float(&mut self, location: Location) -> Result<f64, LolaError> {
        match self.byte(location)? {
            0xca => Ok(f64::from(f32::from_be_bytes(self.take_array(location)?))),
            0xcb => Ok(f64::from_be_bytes(self.take_array(location)?)),
            marker => Err(self.unexpected(location, "a float32 (0xca) or float64 (0xcb)", marker)),
        }
    }

    /// Any MessagePack number (float32/64, positive or negative fixint, uint8..64, int8..64), as f64: LoLA
    /// sends float32, but reference clients accept whatever numeric type a firmware or simulator writes.
    pub(crate) fn number(&mut self, location: Location) -> Result<f64, LolaError> {
        match self.byte(location)? {
            marker @ 0x00..=0x7f => Ok(f64::from(marker)),
            marker @ 0xe0..=0xff => Ok(f64::from(marker as i8)),
            0xca => Ok(f64::from(f32::from_be_bytes(self.take_array(location)?))),
            0xcb => Ok(f64::from_be_bytes(self.take_array(location)?)),
            0xcc => Ok(f64::from(self.byte(location)?)),
            0xcd => Ok(f64::from(u16::from_be_bytes(self.take_array(location)?))),
            0xce => Ok(f64::from(u32::from_be_bytes(self.take_array(location)?))),
            0xcf => Ok(u64::from_be_bytes(self.take_array(location)?) as f64),
            0xd0 => Ok(f64::from(self.byte(location)? as i8)),
            0xd1 => Ok(f64::from(i16::from_be_bytes(self.take_array(location)?))),
            0xd2 => Ok(f64::from(i32::from_be_bytes(self.take_array(location)?))),
            0xd3 => Ok(i64::from_be_bytes(self.take_array(location)?) as f64),
            marker => Err(self.unexpected(location, "a number", marker)),
        }
    }

    /// A positive fixint (0..=127).
    pub(crate) fn positive_fixint(&mut self, location: Location) -> Result<u8, LolaError> {
        match self.byte(location)? {
            marker @ 0x00..=0x7f => Ok(marker),
            marker => Err(self.unexpected(location, "a positive fixint", marker)),
        }
    }

    /// A boolean.
    pub(crate) fn boolean(&mut self, location: Location) -> Result<bool, LolaError> {
        match self.byte(location)? {
            0xc2 => Ok(false),
            0xc3 => Ok(true),
            marker => Err(self.unexpected(location, "a boolean", marker)),
        }
    }

    /// Step over one complete value of any type. Iterative, so deeply nested input cannot exhaust the stack.
    pub(crate) fn skip_value(&mut self) -> Result<(), LolaError> {
        let location = Location::SkippedValue;
        // Values still to skip; every value takes at least one byte, so more than `remaining` is truncation.
        let mut pending: usize = 1;
        while pending > 0 {
            pending -= 1;
            let marker = self.byte(location)?;
            let (payload, children) = match marker {
                0x00..=0x7f | 0xe0..=0xff | 0xc0 | 0xc2 | 0xc3 => (0, 0),
                0x80..=0x8f => (0, 2 * usize::from(marker & 0x0f)),
                0x90..=0x9f => (0, usize::from(marker & 0x0f)),
                0xa0..=0xbf => (usize::from(marker & 0x1f), 0),
                0xcc | 0xd0 => (1, 0),
                0xcd | 0xd1 => (2, 0),
                0xca | 0xce | 0xd2 => (4, 0),
                0xcb | 0xcf | 0xd3 => (8, 0),
                0xd4 => (2, 0),
                0xd5 => (3, 0),
                0xd6 => (5, 0),
                0xd7 => (9, 0),
                0xd8 => (17, 0),
                0xc4 | 0xd9 => (usize::from(self.byte(location)?), 0),
                0xc5 | 0xda => (usize::from(u16::from_be_bytes(self.take_array(location)?)), 0),
                0xc6 | 0xdb => (u32::from_be_bytes(self.take_array(location)?) as usize, 0),
                // ext8/16/32: a length, then a type byte, then the payload.
                0xc7 => (usize::from(self.byte(location)?) + 1, 0),
                0xc8 => (usize::from(u16::from_be_bytes(self.take_array(location)?)) + 1, 0),
                0xc9 => (
                    (u32::from_be_bytes(self.take_array(location)?) as usize).saturating_add(1),
                    0,
                ),
                0xdc => (0, usize::from(u16::from_be_bytes(self.take_array(location)?))),
                0xdd => (0, u32::from_be_bytes(self.take_array(location)?) as usize),
                0xde => (0, 2 * usize::from(u16::from_be_bytes(self.take_array(location)?))),
                0xdf => (
                    0,
                    (u32::from_be_bytes(self.take_array(location)?) as usize).saturating_mul(2),
                ),
                // 0xc1 is the one byte MessagePack never uses.
                _ => return Err(self.unexpected(location, "a MessagePack value", marker)),
            };
            self.take(payload, location)?;
            pending = pending.saturating_add(children);
            if pending > self.remaining() {
                return Err(self.truncated(location));
            }
        }
        Ok(())
    }
}

/// The length of the first complete MessagePack value in `bytes`, or `None` if `bytes` holds only the
/// beginning of one. A byte-stream server (a simulated LoLA socket) uses this to split actuator messages.
///
/// # Errors
/// A byte that cannot start a MessagePack value (0xc1).
pub fn complete_message_length(bytes: &[u8]) -> Result<Option<usize>, LolaError> {
    let mut reader = Reader::new(bytes);
    match reader.skip_value() {
        Ok(()) => Ok(Some(reader.offset())),
        Err(LolaError::Truncated { .. }) => Ok(None),
        Err(other) => Err(other),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_each_header_width() {
        let mut reader = Reader::new(&[0x83, 0xde, 0x01, 0x00, 0xdf, 0, 1, 0, 0]);
        assert_eq!(reader.map_len(Location::TopLevel), Ok(3));
        assert_eq!(reader.map_len(Location::TopLevel), Ok(256));
        assert_eq!(reader.map_len(Location::TopLevel), Ok(65536));
        let mut reader = Reader::new(&[0xa2, b'h', b'i', 0xd9, 1, b'x', 0xda, 0, 0]);
        assert_eq!(reader.string(Location::TopLevel), Ok("hi"));
        assert_eq!(reader.string(Location::TopLevel), Ok("x"));
        assert_eq!(reader.string(Location::TopLevel), Ok(""));
        assert_eq!(reader.remaining(), 0);
    }

    #[test]
    fn floats_of_both_widths() {
        let mut bytes = vec![0xca];
        bytes.extend_from_slice(&(-9.81f32).to_be_bytes());
        bytes.push(0xcb);
        bytes.extend_from_slice(&0.5f64.to_be_bytes());
        let mut reader = Reader::new(&bytes);
        assert_eq!(reader.float(Location::TopLevel), Ok(f64::from(-9.81f32)));
        assert_eq!(reader.float(Location::TopLevel), Ok(0.5));
    }

    #[test]
    fn wrong_marker_names_offset_and_marker() {
        let mut reader = Reader::new(&[0x01, 0xc3]);
        assert_eq!(reader.positive_fixint(Location::TopLevel), Ok(1));
        let error = reader.float(Location::Element {
            key: "Position",
            index: 3,
        });
        assert_eq!(
            error,
            Err(LolaError::UnexpectedMarker {
                location: Location::Element {
                    key: "Position",
                    index: 3
                },
                expected: "a float32 (0xca) or float64 (0xcb)",
                marker: 0xc3,
                offset: 1,
            })
        );
        let message = error.map_err(|e| e.to_string()).err().unwrap_or_default();
        assert!(
            message.contains("`Position`[3]") && message.contains("0xc3"),
            "{message}"
        );
    }

    #[test]
    fn skips_nested_values_and_measures_them() {
        // {"a": [1, {"b": nil}], "c": bin8(2)} followed by one extra byte.
        let bytes = [
            0x82, 0xa1, b'a', 0x92, 0x01, 0x81, 0xa1, b'b', 0xc0, 0xa1, b'c', 0xc4, 2, 9, 9, 0xff,
        ];
        assert_eq!(complete_message_length(&bytes), Ok(Some(bytes.len() - 1)));
        for cut in 0..bytes.len() - 1 {
            assert_eq!(complete_message_length(&bytes[..cut]), Ok(None), "cut at {cut}");
        }
        assert!(complete_message_length(&[0xc1]).is_err());
    }

    #[test]
    fn huge_declared_lengths_are_truncation_not_allocation() {
        assert_eq!(complete_message_length(&[0xdd, 0xff, 0xff, 0xff, 0xff]), Ok(None));
        assert_eq!(complete_message_length(&[0xdf, 0xff, 0xff, 0xff, 0xff]), Ok(None));
        assert_eq!(complete_message_length(&[0xc9, 0xff, 0xff, 0xff, 0xff]), Ok(None));
        let mut reader = Reader::new(&[0xdb, 0xff, 0xff, 0xff, 0xff, b'a']);
        assert!(matches!(
            reader.string(Location::TopLevel),
            Err(LolaError::Truncated { .. })
        ));
    }

    #[test]
    fn deep_nesting_does_not_overflow_the_stack() {
        let bytes = vec![0x91; 100_000];
        assert_eq!(complete_message_length(&bytes), Ok(None));
    }
}
