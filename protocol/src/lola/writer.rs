//! A minimal MessagePack writer for LoLA messages: always the same marker for the same kind of value
//! (float32 for numbers, array16 for 16 or more elements), so a message's layout never depends on its
//! values. It writes into any [`Sink`]: a fixed array for sensor messages, a reused `Vec` for actuators.

/// Where encoded bytes go.
pub(crate) trait Sink {
    /// Append `bytes`.
    fn put(&mut self, bytes: &[u8]);
}

impl Sink for Vec<u8> {
    fn put(&mut self, bytes: &[u8]) {
        self.extend_from_slice(bytes);
    }
}

/// A fixed buffer. Writing past its end is recorded rather than panicking, so the caller can report it.
#[derive(Debug)]
pub(crate) struct SliceSink<'a> {
    buffer: &'a mut [u8],
    length: usize,
    overflowed: bool,
}

impl<'a> SliceSink<'a> {
    /// Write from the start of `buffer`.
    pub(crate) fn new(buffer: &'a mut [u8]) -> Self {
        SliceSink {
            buffer,
            length: 0,
            overflowed: false,
        }
    }

    /// Bytes written so far, counting any that did not fit.
    pub(crate) fn length(&self) -> usize {
        self.length
    }

    /// Whether some bytes did not fit.
    pub(crate) fn overflowed(&self) -> bool {
        self.overflowed
    }
}

impl Sink for SliceSink<'_> {
    fn put(&mut self, bytes: &[u8]) {
        let end = self.length.saturating_add(bytes.len());
        match self.buffer.get_mut(self.length..end) {
            Some(target) => target.copy_from_slice(bytes),
            None => self.overflowed = true,
        }
        self.length = end;
    }
}

/// Encoded size of a string of `length` bytes, header included.
pub(crate) fn string_size(length: usize) -> usize {
    match length {
        0..=31 => 1 + length,
        32..=0xff => 2 + length,
        0x100..=0xffff => 3 + length,
        _ => 5 + length,
    }
}

/// A map header for `entries` entries.
pub(crate) fn map_header(sink: &mut impl Sink, entries: usize) {
    match u8::try_from(entries) {
        Ok(small) if small <= 15 => sink.put(&[0x80 | small]),
        _ => match u16::try_from(entries) {
            Ok(medium) => {
                sink.put(&[0xde]);
                sink.put(&medium.to_be_bytes());
            }
            Err(_) => {
                sink.put(&[0xdf]);
                sink.put(&u32::try_from(entries).unwrap_or(u32::MAX).to_be_bytes());
            }
        },
    }
}

/// An array header for `elements` elements.
pub(crate) fn array_header(sink: &mut impl Sink, elements: usize) {
    match u8::try_from(elements) {
        Ok(small) if small <= 15 => sink.put(&[0x90 | small]),
        _ => match u16::try_from(elements) {
            Ok(medium) => {
                sink.put(&[0xdc]);
                sink.put(&medium.to_be_bytes());
            }
            Err(_) => {
                sink.put(&[0xdd]);
                sink.put(&u32::try_from(elements).unwrap_or(u32::MAX).to_be_bytes());
            }
        },
    }
}

/// A string in the shortest MessagePack form.
pub(crate) fn string(sink: &mut impl Sink, text: &str) {
    let bytes = text.as_bytes();
    match bytes.len() {
        length @ 0..=31 => sink.put(&[0xa0 | (length as u8)]),
        length @ 32..=0xff => sink.put(&[0xd9, length as u8]),
        length @ 0x100..=0xffff => {
            sink.put(&[0xda]);
            sink.put(&(length as u16).to_be_bytes());
        }
        length => {
            sink.put(&[0xdb]);
            sink.put(&u32::try_from(length).unwrap_or(u32::MAX).to_be_bytes());
        }
    }
    sink.put(bytes);
}

/// One float32.
pub(crate) fn float32(sink: &mut impl Sink, value: f32) {
    sink.put(&[0xca]);
    sink.put(&value.to_be_bytes());
}

/// An array of float32 values.
pub(crate) fn float32_array(sink: &mut impl Sink, values: &[f32]) {
    array_header(sink, values.len());
    for value in values {
        float32(sink, *value);
    }
}

/// A key followed by an array of float32 values.
pub(crate) fn float32_entry(sink: &mut impl Sink, key: &str, values: &[f32]) {
    string(sink, key);
    float32_array(sink, values);
}

/// A boolean.
pub(crate) fn boolean(sink: &mut impl Sink, value: bool) {
    sink.put(&[if value { 0xc3 } else { 0xc2 }]);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn headers_switch_width_at_the_msgpack_boundaries() {
        let mut out = Vec::new();
        array_header(&mut out, 15);
        array_header(&mut out, 16);
        array_header(&mut out, 25);
        map_header(&mut out, 13);
        map_header(&mut out, 16);
        assert_eq!(out, [0x9f, 0xdc, 0, 16, 0xdc, 0, 25, 0x8d, 0xde, 0, 16]);
    }

    #[test]
    fn strings_and_their_sizes_agree() {
        for length in [0, 5, 20, 31, 32, 255, 256, 70_000] {
            let text = "x".repeat(length);
            let mut out = Vec::new();
            string(&mut out, &text);
            assert_eq!(out.len(), string_size(length), "length {length}");
        }
    }

    #[test]
    fn slice_sink_records_overflow_instead_of_panicking() {
        let mut buffer = [0u8; 4];
        let mut sink = SliceSink::new(&mut buffer);
        float32(&mut sink, 1.0);
        assert!(sink.overflowed());
        assert_eq!(sink.length(), 5);
        let mut buffer = [0u8; 5];
        let mut sink = SliceSink::new(&mut buffer);
        float32(&mut sink, 1.0);
        assert!(!sink.overflowed());
        assert_eq!(buffer, [0xca, 0x3f, 0x80, 0, 0]);
    }
}
