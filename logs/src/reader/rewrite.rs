//! Writing a fresh, finished, indexed MCAP file from records read out of another one: the common end of
//! `recover` and `cut`. Channel and schema ids are kept, so tools that cite them still agree.
//!
//! The file is written next to its destination and renamed into place, so a failed rewrite never leaves
//! a half file under the final name. Every chunk holds messages, so every chunk index and the statistics
//! start at the first message.

use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, McapError, WriteOptions, Writer};

use super::file::RawRecord;
use super::output::{Overwrite, Staged};
use super::scan::{ScannedAttachment, ScannedSchema};
use crate::error::LogsError;

/// What goes into the new file.
pub(crate) struct Contents<'a> {
    pub(crate) schemas: &'a BTreeMap<u16, ScannedSchema>,
    pub(crate) channels: &'a BTreeMap<u16, mcap::records::Channel>,
    pub(crate) messages: &'a [RawRecord],
    pub(crate) metadata: &'a [Metadata],
    pub(crate) attachments: &'a [ScannedAttachment],
}

/// Write `contents` to `destination` through a temporary file in its directory, renamed into place once
/// complete; see [`super::output`] for the refusals, which the caller checks before reading its input.
pub(crate) fn write_finished(
    destination: &Path,
    contents: &Contents<'_>,
    overwrite: Overwrite,
) -> Result<u64, LogsError> {
    let (staged, file) = Staged::create(destination, overwrite)?;
    write_to(file, staged.path(), contents)?;
    staged.commit()?;
    std::fs::metadata(destination)
        .map(|metadata| metadata.len())
        .map_err(|source| LogsError::io("stat written file", destination, source))
}

fn write_to(file: File, path: &Path, contents: &Contents<'_>) -> Result<(), LogsError> {
    let mcap_error = |source: McapError| LogsError::mcap("write", path, source);
    let mut writer = Writer::with_options(
        BufWriter::with_capacity(256 * 1024, file),
        WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .profile("")
            .library(format!("nao-station logs {}", env!("CARGO_PKG_VERSION"))),
    )
    .map_err(mcap_error)?;
    // Metadata and attachments first: the writer closes the open chunk before each of them, and a chunk
    // that holds only schemas and channels has no messages, so its index would say it starts at time 0
    // (1970 on a viewer's timeline). Written before the first schema, they close nothing.
    for metadata in contents.metadata {
        writer.write_metadata(metadata).map_err(mcap_error)?;
    }
    for attachment in contents.attachments {
        writer
            .attach(&Attachment {
                log_time: attachment.log_time,
                create_time: attachment.create_time,
                name: attachment.name.clone(),
                media_type: attachment.media_type.clone(),
                data: attachment.data.as_slice().into(),
            })
            .map_err(mcap_error)?;
    }
    let used_channels: BTreeSet<u16> = contents
        .messages
        .iter()
        .map(|message| message.header.channel_id)
        .collect();
    for (id, channel) in contents.channels {
        if !used_channels.contains(id) {
            continue;
        }
        if let Some(schema) = contents.schemas.get(&channel.schema_id) {
            writer
                .add_schema_with_id(channel.schema_id, &schema.name, &schema.encoding, &schema.data)
                .map_err(mcap_error)?;
        }
        let schema_id = if contents.schemas.contains_key(&channel.schema_id) {
            channel.schema_id
        } else {
            0
        };
        writer
            .add_channel_with_id(
                *id,
                schema_id,
                &channel.topic,
                &channel.message_encoding,
                &channel.metadata,
            )
            .map_err(mcap_error)?;
    }
    for message in contents.messages {
        let header = MessageHeader { ..message.header };
        writer
            .write_to_known_channel(&header, &message.data)
            .map_err(mcap_error)?;
    }
    writer.finish().map_err(mcap_error)?;
    let mut sink = writer.into_inner();
    sink.flush()
        .map_err(|source| LogsError::io("flush", path, source))?;
    sink.get_ref()
        .sync_all()
        .map_err(|source| LogsError::io("fsync", path, source))
}
