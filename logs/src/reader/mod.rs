//! Reading, checking and recovering MCAP files, and statistics for log review.
//!
//! Finished files are read through their summary and indexes ([`LogIndex`], [`info`]); unfinished ones
//! are scanned front to back up to the first damage and rewritten by [`recover`].

mod check;
mod cut;
mod export;
mod file;
mod guard;
mod index;
mod info;
mod output;
mod recover;
mod rewrite;
mod scan;

pub use check::{CheckReport, check};
pub use cut::{CutOptions, CutReport, cut, cut_with};
pub use export::{CSV_RECORD_COLUMNS, ExportFormat, Window, export, export_to_file};
pub use file::is_finished;
pub use index::{IndexedTopic, LogIndex, RecordedMessage, ReplayMessages};
pub use info::{AttachmentSummary, EventSummary, Gap, LogInfo, MetadataEntry, TopicSummary, info, info_file};
pub use output::{Overwrite, check_output};
pub use recover::{
    RecoveryReport, StartupRecovery, default_recovery_path, recover, recover_unfinished_in, recover_with,
};

#[cfg(test)]
mod tests;

#[cfg(test)]
mod damage_tests;
