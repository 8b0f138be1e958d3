//! A tolerant front-to-back scan of a possibly unfinished MCAP file: every complete record up to the first
//! damage (a chunk cut off by a crash, a torn record), with the offset where the good part ends.
//!
//! A chunk is taken whole or not at all, so a scan never yields half of a chunk.

use std::collections::BTreeMap;

use mcap::records::{Channel, MessageHeader, Metadata, Record, SchemaHeader};
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};

use super::file::{RawRecord, chunk_contents};
use super::guard::check_fields;

/// A schema as stored.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct ScannedSchema {
    pub(crate) name: String,
    pub(crate) encoding: String,
    pub(crate) data: Vec<u8>,
}

/// An attachment as stored.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct ScannedAttachment {
    pub(crate) name: String,
    pub(crate) media_type: String,
    pub(crate) log_time: u64,
    pub(crate) create_time: u64,
    pub(crate) data: Vec<u8>,
}

/// Everything a scan found.
#[derive(Debug, Default)]
pub(crate) struct ScannedLog {
    pub(crate) schemas: BTreeMap<u16, ScannedSchema>,
    pub(crate) channels: BTreeMap<u16, Channel>,
    pub(crate) messages: Vec<RawRecord>,
    pub(crate) metadata: Vec<Metadata>,
    pub(crate) attachments: Vec<ScannedAttachment>,
    /// Bytes from the start up to the end of the last complete record.
    pub(crate) good_bytes: u64,
    /// Size of the input.
    pub(crate) total_bytes: u64,
    /// The data section ended properly (a data end record).
    pub(crate) data_end_seen: bool,
    /// Why the scan stopped before the data end, if it did.
    pub(crate) stopped_by: Option<String>,
    /// Chunks read whole.
    pub(crate) chunks: u64,
    /// Messages found without a known channel (dropped from `messages`).
    pub(crate) orphan_messages: u64,
}

/// Scan `bytes` from the start. Never fails: damage ends the scan and is described in `stopped_by`.
pub(crate) fn scan(bytes: &[u8]) -> ScannedLog {
    let mut log = ScannedLog {
        total_bytes: bytes.len() as u64,
        ..ScannedLog::default()
    };
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_end_magic(true)
            .with_emit_chunks(true)
            .with_record_length_limit(bytes.len()),
    );
    let mut remaining = bytes;
    // The reader consumes the 8-byte start magic before the first record.
    let mut offset: u64 = 8;
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let length = need.min(remaining.len());
                reader.insert(length).copy_from_slice(&remaining[..length]);
                reader.notify_read(length);
                remaining = &remaining[length..];
            }
            Ok(LinearReadEvent::Record { data, opcode }) => {
                let record_end = offset + 9 + data.len() as u64;
                match take_record(&mut log, opcode, data) {
                    Ok(Continue::Yes) => {}
                    Ok(Continue::No) => {
                        log.good_bytes = record_end;
                        log.data_end_seen = true;
                        return log;
                    }
                    Err(reason) => {
                        log.stopped_by = Some(format!("{reason} at byte {offset}"));
                        return log;
                    }
                }
                offset = record_end;
                log.good_bytes = offset;
            }
            Err(mcap::McapError::RecordTooLarge {
                opcode: mcap::records::op::CHUNK,
                len: u64::MAX,
            }) => {
                // The writer leaves the length open until it closes a chunk.
                log.stopped_by = Some(format!(
                    "the chunk open when writing stopped (at byte {offset}) was never closed"
                ));
                return log;
            }
            Err(error) => {
                log.stopped_by = Some(format!("{error} at byte {offset}"));
                return log;
            }
        }
    }
    if !log.data_end_seen && log.stopped_by.is_none() {
        log.stopped_by = Some(format!("file ends at byte {offset} without a data end record"));
    }
    log
}

enum Continue {
    Yes,
    No,
}

fn take_record(log: &mut ScannedLog, opcode: u8, data: &[u8]) -> Result<Continue, String> {
    check_fields(opcode, data)?;
    let record = mcap::parse_record(opcode, data).map_err(|error| error.to_string())?;
    match record {
        Record::Schema { header, data } => add_schema(log, header, &data),
        Record::Channel(channel) => {
            log.channels.entry(channel.id).or_insert(channel);
        }
        Record::Message { header, data } => add_message(log, header, data.into_owned()),
        Record::Chunk { .. } => {
            // Decode the whole chunk first: a chunk cut short by a crash contributes nothing.
            let records = chunk_records(data).map_err(|error| format!("chunk: {error}"))?;
            for inner in records {
                match inner {
                    ChunkItem::Schema(header, data) => add_schema(log, header, &data),
                    ChunkItem::Channel(channel) => {
                        log.channels.entry(channel.id).or_insert(channel);
                    }
                    ChunkItem::Message(message) => add_message(log, message.header, message.data),
                }
            }
            log.chunks += 1;
        }
        Record::Attachment { header, data, .. } => log.attachments.push(ScannedAttachment {
            name: header.name,
            media_type: header.media_type,
            log_time: header.log_time,
            create_time: header.create_time,
            data: data.into_owned(),
        }),
        Record::Metadata(metadata) => log.metadata.push(metadata),
        Record::DataEnd(_) | Record::Footer(_) => return Ok(Continue::No),
        _ => {}
    }
    Ok(Continue::Yes)
}

enum ChunkItem {
    Schema(SchemaHeader, Vec<u8>),
    Channel(Channel),
    Message(RawRecord),
}

fn chunk_records(data: &[u8]) -> Result<Vec<ChunkItem>, mcap::McapError> {
    // Rebuild the whole record, so the chunk is read with the length limit and CRC check.
    let mut record = Vec::with_capacity(data.len() + 9);
    record.push(mcap::records::op::CHUNK);
    record.extend_from_slice(&(data.len() as u64).to_le_bytes());
    record.extend_from_slice(data);
    let mut items = Vec::new();
    for inner in chunk_contents(&record)? {
        match inner {
            Record::Schema { header, data } => items.push(ChunkItem::Schema(header, data.into_owned())),
            Record::Channel(channel) => items.push(ChunkItem::Channel(channel)),
            Record::Message { header, data } => items.push(ChunkItem::Message(RawRecord {
                header,
                data: data.into_owned(),
            })),
            _ => {}
        }
    }
    Ok(items)
}

fn add_schema(log: &mut ScannedLog, header: SchemaHeader, data: &[u8]) {
    log.schemas.entry(header.id).or_insert(ScannedSchema {
        name: header.name,
        encoding: header.encoding,
        data: data.to_vec(),
    });
}

fn add_message(log: &mut ScannedLog, header: MessageHeader, data: Vec<u8>) {
    if log.channels.contains_key(&header.channel_id) {
        log.messages.push(RawRecord { header, data });
    } else {
        log.orphan_messages += 1;
    }
}
