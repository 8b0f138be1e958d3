//! Random access to a finished MCAP file: its summary, and chunks and message indexes read on demand, so
//! review and `logs info` never decompress what they do not need.

use std::fs::File;
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

use mcap::records::{ChunkIndex, MessageHeader, MessageIndex, Record, op};
use mcap::sans_io::{
    LinearReadEvent, LinearReader, LinearReaderOptions, SummaryReadEvent, SummaryReader, SummaryReaderOptions,
};
use mcap::{McapError, Summary};

use super::guard::{FOOTER_AND_MAGIC, check_fields, check_records, footer_of, invalid, summary_range};
use crate::error::LogsError;

/// One message as stored, before its channel is looked up.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct RawRecord {
    pub(crate) header: MessageHeader,
    pub(crate) data: Vec<u8>,
}

/// An open, finished MCAP file.
pub(crate) struct LogFile {
    file: File,
    pub(crate) path: PathBuf,
    pub(crate) bytes: u64,
    pub(crate) summary: Summary,
}

impl LogFile {
    /// Open `path` and read its summary; [`LogsError::Unfinished`] if it has none.
    pub(crate) fn open(path: &Path) -> Result<LogFile, LogsError> {
        let mut file = File::open(path).map_err(|source| LogsError::io("open log", path, source))?;
        let bytes = file
            .metadata()
            .map_err(|source| LogsError::io("stat log", path, source))?
            .len();
        let mut magic = Vec::with_capacity(mcap::MAGIC.len());
        (&mut file)
            .take(mcap::MAGIC.len() as u64)
            .read_to_end(&mut magic)
            .map_err(|source| LogsError::io("read log", path, source))?;
        require_magic(path, &magic)?;
        file.seek(SeekFrom::Start(0))
            .map_err(|source| LogsError::io("read log", path, source))?;
        let summary = read_summary(&mut file, bytes)
            .ok()
            .flatten()
            .ok_or_else(|| LogsError::Unfinished {
                path: path.to_path_buf(),
            })?;
        Ok(LogFile {
            file,
            path: path.to_path_buf(),
            bytes,
            summary,
        })
    }

    fn read_range(&mut self, offset: u64, length: u64) -> Result<Vec<u8>, LogsError> {
        let end = offset.checked_add(length).filter(|end| *end <= self.bytes);
        let (Some(_), Ok(length)) = (end, usize::try_from(length)) else {
            return Err(self.corrupt("index points past the end of the file"));
        };
        let mut buffer = vec![0_u8; length];
        self.file
            .seek(SeekFrom::Start(offset))
            .and_then(|_| self.file.read_exact(&mut buffer))
            .map_err(|source| LogsError::io("read log", &self.path, source))?;
        Ok(buffer)
    }

    /// Every message record of one chunk, in file order.
    pub(crate) fn chunk_messages(&mut self, index: &ChunkIndex) -> Result<Vec<RawRecord>, LogsError> {
        let record = self.read_range(index.chunk_start_offset, index.chunk_length)?;
        decode_chunk_record(&record).map_err(|source| LogsError::mcap("read chunk", &self.path, source))
    }

    /// The message index records that follow one chunk (log times per channel, no decompression).
    pub(crate) fn message_indexes(&mut self, index: &ChunkIndex) -> Result<Vec<MessageIndex>, LogsError> {
        let start = index.chunk_start_offset + index.chunk_length;
        let buffer = self.read_range(start, index.message_index_length)?;
        check_records(&buffer)
            .map_err(|reason| LogsError::mcap("read message index", &self.path, invalid(reason)))?;
        let mut indexes = Vec::new();
        for record in mcap::read::LinearReader::sans_magic(&buffer) {
            match record {
                Ok(Record::MessageIndex(message_index)) => indexes.push(message_index),
                Ok(_) => {}
                Err(source) => return Err(LogsError::mcap("read message index", &self.path, source)),
            }
        }
        Ok(indexes)
    }

    /// All metadata records, by name.
    pub(crate) fn metadata(&mut self) -> Vec<mcap::records::Metadata> {
        let indexes = self.summary.metadata_indexes.clone();
        indexes
            .iter()
            .filter_map(|index| {
                let buffer = self.read_range(index.offset, index.length).ok()?;
                check_records(&buffer).ok()?;
                match mcap::read::LinearReader::sans_magic(&buffer).next()? {
                    Ok(Record::Metadata(metadata)) => Some(metadata),
                    _ => None,
                }
            })
            .collect()
    }

    fn corrupt(&self, what: &str) -> LogsError {
        LogsError::mcap(
            "read",
            &self.path,
            McapError::Io(std::io::Error::new(
                std::io::ErrorKind::InvalidData,
                what.to_string(),
            )),
        )
    }
}

/// [`LogsError::NotMcap`] unless `start` (the first bytes of the file at `path`) is the MCAP magic. A file
/// that has it but nothing else is an MCAP file that was never finished, not a foreign one.
pub(crate) fn require_magic(path: &Path, start: &[u8]) -> Result<(), LogsError> {
    if start.starts_with(mcap::MAGIC) {
        Ok(())
    } else {
        Err(LogsError::NotMcap {
            path: path.to_path_buf(),
        })
    }
}

/// The summary of a file, `Ok(None)` if it has none.
pub(crate) fn read_summary(file: &mut File, bytes: u64) -> Result<Option<Summary>, McapError> {
    check_summary_of(file, bytes)?;
    let mut reader = SummaryReader::new_with_options(SummaryReaderOptions::default().with_file_size(bytes));
    while let Some(event) = reader.next_event() {
        match event? {
            SummaryReadEvent::ReadRequest(need) => {
                let read = file.read(reader.insert(need))?;
                reader.notify_read(read);
            }
            SummaryReadEvent::SeekRequest(to) => {
                let position = file.seek(to)?;
                reader.notify_seeked(position);
            }
        }
    }
    Ok(reader.finish())
}

/// Walk the summary section with [`check_records`] before `mcap` parses it.
fn check_summary_of(file: &mut File, bytes: u64) -> Result<(), McapError> {
    let Some(tail_start) = bytes.checked_sub(FOOTER_AND_MAGIC) else {
        return Ok(());
    };
    let mut tail = vec![0_u8; usize::try_from(FOOTER_AND_MAGIC).unwrap_or(0)];
    file.seek(SeekFrom::Start(tail_start))?;
    file.read_exact(&mut tail)?;
    let Some((start, end)) = summary_range(bytes, footer_of(&tail)).map_err(invalid)? else {
        return Ok(());
    };
    let length =
        usize::try_from(end - start).map_err(|_| invalid(format!("summary of {} bytes", end - start)))?;
    let mut summary = vec![0_u8; length];
    file.seek(SeekFrom::Start(start))?;
    file.read_exact(&mut summary)?;
    check_records(&summary).map_err(|reason| invalid(format!("summary section: {reason}")))?;
    // The summary reader expects the file as it was handed over.
    file.seek(SeekFrom::Start(0))?;
    Ok(())
}

/// Whether `path` is a finished MCAP file (end magic and a readable summary).
pub fn is_finished(path: &Path) -> bool {
    let Ok(mut file) = File::open(path) else {
        return false;
    };
    let Ok(metadata) = file.metadata() else {
        return false;
    };
    matches!(read_summary(&mut file, metadata.len()), Ok(Some(_)))
}

/// Decode a whole chunk record (opcode and length included) into its messages.
pub(crate) fn decode_chunk_record(record: &[u8]) -> Result<Vec<RawRecord>, McapError> {
    let mut messages = Vec::new();
    for inner in chunk_contents(record)? {
        if let Record::Message { header, data } = inner {
            messages.push(RawRecord {
                header,
                data: data.into_owned(),
            });
        }
    }
    Ok(messages)
}

/// The largest record a reader accepts inside or as a chunk. The recorder closes chunks at 4 MiB; a
/// damaged length must not make the reader allocate more than this.
pub(crate) const LARGEST_RECORD: usize = 256 * 1024 * 1024;

/// The records inside one whole chunk record (opcode and length included), decompressed with the record
/// length limit applied inside the chunk too, and the chunk's CRC checked, so damaged bytes give an error
/// instead of a huge allocation or garbage.
pub(crate) fn chunk_contents(record: &[u8]) -> Result<Vec<Record<'static>>, McapError> {
    if record.first() != Some(&op::CHUNK) {
        return Err(McapError::BadIndex);
    }
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_start_magic(true)
            .with_skip_end_magic(true)
            .with_validate_chunk_crcs(true)
            .with_record_length_limit(LARGEST_RECORD),
    );
    let mut remaining = record;
    let mut records = Vec::new();
    while let Some(event) = reader.next_event() {
        match event? {
            LinearReadEvent::ReadRequest(need) => {
                let length = need.min(remaining.len());
                reader.insert(length).copy_from_slice(&remaining[..length]);
                reader.notify_read(length);
                remaining = &remaining[length..];
            }
            LinearReadEvent::Record { data, opcode } => {
                check_fields(opcode, data).map_err(invalid)?;
                records.push(mcap::parse_record(opcode, data)?.into_owned());
            }
        }
    }
    Ok(records)
}
