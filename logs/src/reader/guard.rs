//! Length checks on MCAP records before `mcap` parses them.
//!
//! Why: mcap 0.26 parses records with binrw, which reserves the declared size of a length-prefixed field
//! (a string, a byte array, a map) before it reads it. In a damaged file, one bad prefix inside an
//! otherwise well-sized record asks for gigabytes, allocation fails and the process aborts; that is not a
//! panic, so nothing can catch it. Every record body is therefore walked here first, field by field,
//! and any prefix longer than what is left of its record is refused with the field's name. The layouts are
//! the MCAP specification's.

use mcap::records::op;

/// The footer record plus the end magic: opcode, length, 20 bytes of fields, 8 bytes of magic.
pub(crate) const FOOTER_AND_MAGIC: u64 = 1 + 8 + 20 + 8;

/// Refuse `body` (a record of `opcode`, without opcode and length) if a length prefix in it points past its
/// end.
pub(crate) fn check_fields(opcode: u8, body: &[u8]) -> Result<(), String> {
    let mut fields = Fields {
        body,
        position: 0,
        opcode,
    };
    match opcode {
        op::HEADER => {
            fields.string("profile")?;
            fields.string("library")?;
        }
        op::SCHEMA => {
            fields.fixed(2, "id")?;
            fields.string("name")?;
            fields.string("encoding")?;
            fields.bytes_u32("data")?;
        }
        op::CHANNEL => {
            fields.fixed(4, "id and schema_id")?;
            fields.string("topic")?;
            fields.string("message_encoding")?;
            fields.string_map("metadata")?;
        }
        op::CHUNK => {
            fields.fixed(28, "times, uncompressed size and CRC")?;
            fields.string("compression")?;
            fields.bytes_u64("records")?;
        }
        op::MESSAGE_INDEX => {
            fields.fixed(2, "channel_id")?;
            fields.bytes_u32("records")?;
        }
        op::CHUNK_INDEX => {
            fields.fixed(32, "times and chunk offsets")?;
            fields.bytes_u32("message_index_offsets")?;
            fields.fixed(8, "message_index_length")?;
            fields.string("compression")?;
        }
        op::ATTACHMENT => {
            fields.fixed(16, "log and create times")?;
            fields.string("name")?;
            fields.string("media_type")?;
            fields.bytes_u64("data")?;
        }
        op::ATTACHMENT_INDEX => {
            fields.fixed(40, "offsets, times and data size")?;
            fields.string("name")?;
            fields.string("media_type")?;
        }
        op::STATISTICS => {
            fields.fixed(42, "counts and times")?;
            fields.bytes_u32("channel_message_counts")?;
        }
        op::METADATA => {
            fields.string("name")?;
            fields.string_map("metadata")?;
        }
        op::METADATA_INDEX => {
            fields.fixed(16, "offset and length")?;
            fields.string("name")?;
        }
        // Fixed layouts (message, footer, summary offset, data end) cannot over-allocate.
        _ => {}
    }
    Ok(())
}

/// Walk a run of whole records (opcode, u64 length, body) and check each one's fields.
pub(crate) fn check_records(mut records: &[u8]) -> Result<(), String> {
    let mut offset = 0_usize;
    while !records.is_empty() {
        let (opcode, length) = match records {
            [opcode, length @ ..] if length.len() >= 8 => (*opcode, read_u64(length)),
            _ => {
                return Err(format!(
                    "a record header is cut short at byte {offset} of the section"
                ));
            }
        };
        let rest = &records[9..];
        let length = usize::try_from(length)
            .ok()
            .filter(|length| *length <= rest.len())
            .ok_or_else(|| {
                format!(
                    "record 0x{opcode:02x} at byte {offset} claims {length} bytes, {} remain",
                    rest.len()
                )
            })?;
        check_fields(opcode, &rest[..length])?;
        records = &rest[length..];
        offset += 9 + length;
    }
    Ok(())
}

/// Check the record an index points at (`offset`, `length` in the whole `file`) before `mcap::read`'s
/// `metadata` or `attachment` parses it: inside the file, with no overflow, its fields within it.
pub(crate) fn check_indexed_record(file: &[u8], offset: u64, length: u64) -> Result<(), String> {
    let range = offset
        .checked_add(length)
        .filter(|end| *end <= file.len() as u64)
        .and_then(|end| Some(usize::try_from(offset).ok()?..usize::try_from(end).ok()?))
        .ok_or_else(|| format!("an index points at bytes {offset}+{length}, past the end of the file"))?;
    check_records(&file[range])
}

/// Check the summary section of a whole file (the records between the footer's `summary_start` and the
/// footer), which `mcap`'s summary readers parse. A file without a summary passes.
pub(crate) fn check_summary_section(file: &[u8]) -> Result<(), String> {
    let Some(range) = summary_range(file.len() as u64, footer_of(file))? else {
        return Ok(());
    };
    let start = usize::try_from(range.0).map_err(|_| "summary start out of range".to_string())?;
    let end = usize::try_from(range.1).map_err(|_| "summary end out of range".to_string())?;
    check_records(&file[start..end]).map_err(|reason| format!("summary section: {reason}"))
}

/// The footer's fields, if `file` (a whole file, or at least its last [`FOOTER_AND_MAGIC`] bytes) ends in a
/// footer. Only the opcode is checked, not the record's length: mcap's summary reader ignores the length
/// too, so a footer with a wrong length must still have its summary checked (a crafted 3.7 KB file with a
/// footer length of 21 once slipped a schema whose name claimed 2.5 GB past this guard).
pub(crate) fn footer_of(file: &[u8]) -> Option<[u8; 20]> {
    let footer_start = file.len().checked_sub(usize::try_from(FOOTER_AND_MAGIC).ok()?)?;
    let footer = &file[footer_start..];
    if footer[0] != op::FOOTER {
        return None;
    }
    footer[9..29].try_into().ok()
}

/// Where the summary section lies, from the file size and the footer's fields: `Ok(None)` for no footer or
/// no summary. A summary start past the footer's start is refused: mcap would parse the footer's own bytes
/// as summary records.
pub(crate) fn summary_range(file_size: u64, footer: Option<[u8; 20]>) -> Result<Option<(u64, u64)>, String> {
    let Some(footer) = footer else {
        return Ok(None);
    };
    let summary_start = read_u64(&footer);
    let Some(footer_start) = file_size.checked_sub(FOOTER_AND_MAGIC) else {
        return Ok(None);
    };
    if summary_start == 0 {
        return Ok(None);
    }
    if summary_start > footer_start {
        return Err(format!(
            "the footer's summary start {summary_start} lies past the footer at byte {footer_start}"
        ));
    }
    Ok(Some((summary_start, footer_start)))
}

/// A refusal from this module as the `mcap` error the readers already report.
pub(crate) fn invalid(reason: String) -> mcap::McapError {
    mcap::McapError::Io(std::io::Error::new(std::io::ErrorKind::InvalidData, reason))
}

fn read_u64(bytes: &[u8]) -> u64 {
    let mut le = [0_u8; 8];
    let available = bytes.len().min(8);
    le[..available].copy_from_slice(&bytes[..available]);
    u64::from_le_bytes(le)
}

struct Fields<'a> {
    body: &'a [u8],
    position: usize,
    opcode: u8,
}

impl Fields<'_> {
    fn remaining(&self) -> usize {
        self.body.len().saturating_sub(self.position)
    }

    fn refuse(&self, field: &str, wanted: u64) -> String {
        format!(
            "record 0x{:02x}: field {field} claims {wanted} bytes at byte {} of the record, {} remain",
            self.opcode,
            self.position,
            self.remaining()
        )
    }

    fn fixed(&mut self, length: usize, field: &str) -> Result<(), String> {
        if length > self.remaining() {
            return Err(self.refuse(field, length as u64));
        }
        self.position += length;
        Ok(())
    }

    fn prefixed(&mut self, prefix: usize, field: &str) -> Result<usize, String> {
        self.fixed(prefix, field)?;
        let declared = read_u64(&self.body[self.position - prefix..self.position]);
        let length = usize::try_from(declared)
            .ok()
            .filter(|length| *length <= self.remaining())
            .ok_or_else(|| self.refuse(field, declared))?;
        let start = self.position;
        self.position += length;
        Ok(start)
    }

    fn string(&mut self, field: &str) -> Result<(), String> {
        self.prefixed(4, field).map(|_| ())
    }

    fn bytes_u32(&mut self, field: &str) -> Result<(), String> {
        self.prefixed(4, field).map(|_| ())
    }

    fn bytes_u64(&mut self, field: &str) -> Result<(), String> {
        self.prefixed(8, field).map(|_| ())
    }

    /// A map of strings to strings: its byte length, then every key and value inside it.
    fn string_map(&mut self, field: &str) -> Result<(), String> {
        let start = self.prefixed(4, field)?;
        let mut entries = Fields {
            body: &self.body[start..self.position],
            position: 0,
            opcode: self.opcode,
        };
        while entries.remaining() > 0 {
            entries.string(field)?;
            entries.string(field)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn string(text: &str) -> Vec<u8> {
        let mut bytes = (text.len() as u32).to_le_bytes().to_vec();
        bytes.extend_from_slice(text.as_bytes());
        bytes
    }

    fn metadata_body(name_length: u32) -> Vec<u8> {
        let mut body = name_length.to_le_bytes().to_vec();
        body.extend_from_slice(b"name");
        let map = [string("key"), string("value")].concat();
        body.extend_from_slice(&(map.len() as u32).to_le_bytes());
        body.extend_from_slice(&map);
        body
    }

    #[test]
    fn a_well_formed_record_passes_and_a_huge_prefix_is_refused_by_name() {
        assert_eq!(check_fields(op::METADATA, &metadata_body(4)), Ok(()));
        let refused = check_fields(op::METADATA, &metadata_body(3_422_552_083)).unwrap_err();
        assert!(
            refused.contains("field name claims 3422552083 bytes"),
            "{refused}"
        );
        let mut body = metadata_body(4);
        // A key inside the map that claims more than the map holds.
        body[12..16].copy_from_slice(&1_000_u32.to_le_bytes());
        let refused = check_fields(op::METADATA, &body).unwrap_err();
        assert!(refused.contains("field metadata"), "{refused}");
    }

    #[test]
    fn a_record_run_is_walked_and_a_torn_one_is_refused() {
        let body = metadata_body(4);
        let mut run = vec![op::METADATA];
        run.extend_from_slice(&(body.len() as u64).to_le_bytes());
        run.extend_from_slice(&body);
        assert_eq!(check_records(&run), Ok(()));
        run.truncate(run.len() - 1);
        assert!(check_records(&run).unwrap_err().contains("claims"));
    }
}
