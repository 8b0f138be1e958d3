//! `logs check`: is this file sound? Finished, summary consistent with the data, every chunk readable,
//! every message on a known channel and valid JSON.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use super::file::{is_finished, require_magic};
use super::scan::scan;
use crate::error::LogsError;

/// What `check` found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckReport {
    /// Has a summary and footer.
    pub finished: bool,
    /// Messages read front to back.
    pub messages: u64,
    /// Chunks read.
    pub chunks: u64,
    /// Everything wrong, one line each; empty means the file is sound.
    pub problems: Vec<String>,
}

impl CheckReport {
    /// No problems.
    pub fn is_ok(&self) -> bool {
        self.problems.is_empty()
    }
}

/// Check `path` front to back, and against its summary when it has one.
pub fn check(path: &Path) -> Result<CheckReport, LogsError> {
    let bytes = std::fs::read(path).map_err(|source| LogsError::io("read log", path, source))?;
    require_magic(path, &bytes)?;
    let log = scan(&bytes);
    let mut problems = Vec::new();
    let finished = is_finished(path);
    if !finished {
        problems.push("not finished: no summary or footer (run `station logs recover`)".to_string());
    }
    if let Some(reason) = &log.stopped_by {
        problems.push(format!("data section damaged: {reason}"));
    }
    if log.orphan_messages > 0 {
        problems.push(format!("{} messages on unknown channels", log.orphan_messages));
    }
    let mut counts: BTreeMap<u16, u64> = BTreeMap::new();
    let mut bad_json = 0_u64;
    for message in &log.messages {
        *counts.entry(message.header.channel_id).or_default() += 1;
        let is_json = log
            .channels
            .get(&message.header.channel_id)
            .is_some_and(|channel| channel.message_encoding == "json");
        if is_json && serde_json::from_slice::<serde_json::Value>(&message.data).is_err() {
            bad_json += 1;
        }
    }
    if bad_json > 0 {
        problems.push(format!("{bad_json} json messages do not parse"));
    }
    for channel in log.channels.values() {
        if channel.schema_id != 0 && !log.schemas.contains_key(&channel.schema_id) {
            problems.push(format!(
                "topic {} refers to missing schema {}",
                channel.topic, channel.schema_id
            ));
        }
    }
    if finished {
        let summary = super::guard::check_summary_section(&bytes)
            .map_err(super::guard::invalid)
            .and_then(|()| mcap::Summary::read(&bytes));
        match summary {
            Ok(Some(summary)) => {
                if let Some(stats) = &summary.stats {
                    if stats.message_count != log.messages.len() as u64 {
                        problems.push(format!(
                            "summary counts {} messages, the data holds {}",
                            stats.message_count,
                            log.messages.len()
                        ));
                    }
                    for (channel, count) in &stats.channel_message_counts {
                        let found = counts.get(channel).copied().unwrap_or(0);
                        if found != *count {
                            problems.push(format!(
                                "channel {channel}: summary counts {count}, the data holds {found}"
                            ));
                        }
                    }
                }
                if summary.chunk_indexes.len() as u64 != log.chunks {
                    problems.push(format!(
                        "summary indexes {} chunks, the data holds {}",
                        summary.chunk_indexes.len(),
                        log.chunks
                    ));
                }
            }
            Ok(None) => problems.push("summary missing".to_string()),
            Err(error) => problems.push(format!("summary unreadable: {error}")),
        }
    }
    Ok(CheckReport {
        finished,
        messages: log.messages.len() as u64,
        chunks: log.chunks,
        problems,
    })
}
