//! `logs cut`: a small finished file holding one time window of a log, with its session metadata and
//! loaded files, for sharing.
//!
//! A cut describes itself: the source's `recorder` record (whose counts are the whole session's) is kept
//! as `source_recorder`, and a `cut` record gives the window, the source and the cut's own message count.
//! Topics that hold state a reader needs from before the window (the station's configuration, which
//! replay rebuilds the core from, is recorded once at the start) can be carried: the latest message of
//! each at the window's start goes in, stamped with the window's first log time so the timeline still
//! starts at the first message; the `cut` record lists each carried topic with its original time.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mcap::records::{Channel, MessageHeader, Metadata};

use super::export::Window;
use super::file::RawRecord;
use super::index::{LogIndex, RecordedMessage};
use super::output::{Overwrite, check_output};
use super::rewrite::{Contents, write_finished};
use super::scan::{ScannedAttachment, ScannedSchema};
use crate::error::LogsError;

/// What `cut` wrote.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CutReport {
    /// Messages in the new file (carried ones included).
    pub messages: u64,
    /// Of those, messages carried from before the window.
    pub carried: u64,
    /// Its size.
    pub bytes: u64,
}

/// How to cut.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct CutOptions {
    /// Replace an existing output (never the input).
    pub overwrite: Overwrite,
    /// Topics whose latest message at the window's start is carried into the cut (see the module docs).
    pub carry: Vec<String>,
}

/// Write messages of `input` inside `window` to `output`, finished and indexed; `output` must not exist
/// yet and nothing is carried (see [`cut_with`]).
pub fn cut(input: &Path, window: Window, output: &Path) -> Result<CutReport, LogsError> {
    cut_with(input, window, output, &CutOptions::default())
}

/// [`cut`] with options.
pub fn cut_with(
    input: &Path,
    window: Window,
    output: &Path,
    options: &CutOptions,
) -> Result<CutReport, LogsError> {
    // The output may be none of a split session's parts.
    let parts = crate::parts::session_parts(input)?;
    let inputs: Vec<&Path> = parts.iter().map(PathBuf::as_path).collect();
    check_output(&inputs, output, options.overwrite)?;
    let mut index = LogIndex::open(input)?;
    let (start, end) = window.to_unix_ns(index.start_unix_ns())?;
    let window_messages = index.messages_between(start, end)?;
    let first_time = window_messages.first().map(|message| message.log_time_unix_ns);
    let mut messages: Vec<RecordedMessage> = Vec::new();
    let mut carried_from: Vec<String> = Vec::new();
    if let Some(first_time) = first_time {
        for topic in &options.carry {
            let known = index.topics().iter().any(|known| &known.topic == topic);
            let already = window_messages
                .iter()
                .take_while(|message| message.log_time_unix_ns == first_time)
                .any(|message| message.topic.as_ref() == topic);
            if !known || already {
                continue;
            }
            if let Some(mut latest) = index.latest_at(topic, start)? {
                carried_from.push(format!("{topic}@{}", latest.log_time_unix_ns));
                latest.log_time_unix_ns = first_time;
                messages.push(latest);
            }
        }
    }
    let carried = messages.len() as u64;
    messages.extend(window_messages);
    // Channels and schemas come from the summary; ids are kept as they were.
    // A split session's channels and metadata come from its first part (every part has the same).
    let first_part = index
        .files()
        .first()
        .map(|part| part.to_path_buf())
        .unwrap_or_else(|| input.to_path_buf());
    let summary_file = first_part.as_path();
    let bytes =
        std::fs::read(summary_file).map_err(|source| LogsError::io("read log", summary_file, source))?;
    let summary = super::guard::check_summary_section(&bytes)
        .map_err(super::guard::invalid)
        .and_then(|()| mcap::Summary::read(&bytes))
        .map_err(|source| LogsError::mcap("read summary", summary_file, source))?
        .ok_or_else(|| LogsError::Unfinished {
            path: summary_file.to_path_buf(),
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
    let mut metadata: Vec<Metadata> = summary
        .metadata_indexes
        .iter()
        .filter(|index| super::guard::check_indexed_record(&bytes, index.offset, index.length).is_ok())
        .filter_map(|metadata_index| mcap::read::metadata(&bytes, metadata_index).ok())
        .map(|mut record| {
            if record.name == "recorder" {
                record.name = "source_recorder".into();
            }
            record
        })
        .collect();
    let source_messages = summary
        .stats
        .as_ref()
        .map(|stats| stats.message_count)
        .unwrap_or(0);
    let mut cut_record = BTreeMap::new();
    cut_record.insert("source".to_string(), input.display().to_string());
    cut_record.insert("source_messages".to_string(), source_messages.to_string());
    cut_record.insert("messages".to_string(), records.len().to_string());
    cut_record.insert("carried".to_string(), carried_from.join(","));
    cut_record.insert("from_unix_ns".to_string(), start.to_string());
    cut_record.insert("to_unix_ns".to_string(), end.to_string());
    cut_record.insert("from_s".to_string(), window.from_s.unwrap_or(0.0).to_string());
    cut_record.insert(
        "to_s".to_string(),
        window.to_s.map(|to| to.to_string()).unwrap_or_default(),
    );
    metadata.push(Metadata {
        name: "cut".into(),
        metadata: cut_record,
    });
    let attachments: Vec<ScannedAttachment> = summary
        .attachment_indexes
        .iter()
        .filter(|index| super::guard::check_indexed_record(&bytes, index.offset, index.length).is_ok())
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
        options.overwrite,
    )?;
    Ok(CutReport {
        messages: records.len() as u64,
        carried,
        bytes: written,
    })
}
