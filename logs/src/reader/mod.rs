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
mod recover;
mod rewrite;
mod scan;

pub use check::{CheckReport, check};
pub use cut::{CutReport, cut};
pub use export::{ExportFormat, Window, export};
pub use file::is_finished;
pub use index::{IndexedTopic, LogIndex, RecordedMessage, ReplayMessages};
pub use info::{AttachmentSummary, EventSummary, Gap, LogInfo, MetadataEntry, TopicSummary, info};
pub use recover::{RecoveryReport, StartupRecovery, default_recovery_path, recover, recover_unfinished_in};

#[cfg(test)]
mod tests;

#[cfg(test)]
mod damage_tests;
