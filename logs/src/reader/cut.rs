//! `logs cut`: a small finished file holding one time window of a log, with its session metadata and
//! loaded files, for sharing.

use std::collections::BTreeMap;
use std::path::Path;

use mcap::records::{Channel, MessageHeader};

use super::export::Window;
use super::file::RawRecord;
use super::index::LogIndex;
use super::rewrite::{Contents, write_finished};
use super::scan::{ScannedAttachment, ScannedSchema};
use crate::error::LogsError;

/// What `cut` wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CutReport {
    /// Messages in the new file.
    pub messages: u64,
    /// Its size.
    pub bytes: u64,
}

/// Write messages of `input` inside `window` to `output`, finished and indexed.
pub fn cut(input: &Path, window: Window, output: &Path) -> Result<CutReport, LogsError> {
    let mut index = LogIndex::open(input)?;
    let (start, end) = window.to_unix_ns(index.start_unix_ns())?;
    let messages = index.messages_between(start, end)?;
    // Channels and schemas come from the summary; ids are kept as they were.
    let bytes = std::fs::read(input).map_err(|source| LogsError::io("read log", input, source))?;
    let summary = super::guard::check_summary_section(&bytes)
        .map_err(super::guard::invalid)
        .and_then(|()| mcap::Summary::read(&bytes))
        .map_err(|source| LogsError::mcap("read summary", input, source))?
        .ok_or_else(|| LogsError::Unfinished {
            path: input.to_path_buf(),
        })?;
    let mut schemas = BTreeMap::new();
    let mut channels = BTreeMap::new();
    let mut topic_ids: BTreeMap<String, u16> = BTreeMap::new();
    for (id, channel) in &summary.channels {
        let schema_id = channel.schema.as_ref().map(|schema| schema.id).unwrap_or(0);
        if let Some(schema) = &channel.schema {
            schemas.insert(
                schema.id,
                ScannedSchema {
                    name: schema.name.clone(),
                    encoding: schema.encoding.clone(),
                    data: schema.data.to_vec(),
                },
            );
        }
        channels.insert(
            *id,
            Channel {
                id: *id,
                schema_id,
                topic: channel.topic.clone(),
                message_encoding: channel.message_encoding.clone(),
                metadata: channel.metadata.clone(),
            },
        );
        topic_ids.insert(channel.topic.clone(), *id);
    }
    let records: Vec<RawRecord> = messages
        .into_iter()
        .filter_map(|message| {
            let channel_id = *topic_ids.get(message.topic.as_ref())?;
            Some(RawRecord {
                header: MessageHeader {
                    channel_id,
                    sequence: message.sequence,
                    log_time: message.log_time_unix_ns,
                    publish_time: message.publish_time_unix_ns,
                },
                data: message.data,
            })
        })
        .collect();
    let metadata: Vec<mcap::records::Metadata> = summary
        .metadata_indexes
        .iter()
        .filter_map(|metadata_index| mcap::read::metadata(&bytes, metadata_index).ok())
        .collect();
    let attachments: Vec<ScannedAttachment> = summary
        .attachment_indexes
        .iter()
        .filter_map(|attachment_index| mcap::read::attachment(&bytes, attachment_index).ok())
        .map(|attachment| ScannedAttachment {
            name: attachment.name,
            media_type: attachment.media_type,
            log_time: attachment.log_time,
            create_time: attachment.create_time,
            data: attachment.data.into_owned(),
        })
        .collect();
    let written = write_finished(
        output,
        &Contents {
            schemas: &schemas,
            channels: &channels,
            messages: &records,
            metadata: &metadata,
            attachments: &attachments,
        },
    )?;
    Ok(CutReport {
        messages: records.len() as u64,
        bytes: written,
    })
}
