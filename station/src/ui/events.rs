//! The events log the screen shows: recent happenings (falls, switches, warnings, acks refused) with their
//! session time and severity. Bounded, so a long session cannot grow it without limit.

use std::collections::VecDeque;
use std::time::Duration;

/// How many events are kept.
pub const EVENT_LOG_CAPACITY: usize = 64;

/// How much an event matters, which decides its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Severity {
    /// Routine.
    #[default]
    Info,
    /// Worth a look.
    Warning,
    /// Needs action now (fall, emergency stop, link lost).
    Critical,
}

/// One line of the log.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EventEntry {
    /// Session time.
    pub at: Duration,
    /// How much it matters.
    pub severity: Severity,
    /// What happened.
    pub text: String,
}

/// The newest [`EVENT_LOG_CAPACITY`] events, oldest first.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct EventLog {
    entries: VecDeque<EventEntry>,
    /// Events ever pushed, including those dropped since, so a reader can ask for what is new.
    total: u64,
}

impl EventLog {
    /// Append an event, dropping the oldest when full.
    pub fn push(&mut self, at: Duration, severity: Severity, text: impl Into<String>) {
        if self.entries.len() == EVENT_LOG_CAPACITY {
            self.entries.pop_front();
        }
        self.entries.push_back(EventEntry {
            at,
            severity,
            text: text.into(),
        });
        self.total += 1;
    }

    /// How many events were ever pushed.
    pub fn total(&self) -> u64 {
        self.total
    }

    /// The events pushed after the first `seen` that are still held, oldest first: what a reader that
    /// had seen `seen` events has not seen yet (less any that were dropped in between).
    pub fn since(&self, seen: u64) -> impl Iterator<Item = &EventEntry> {
        let unseen = usize::try_from(self.total.saturating_sub(seen)).unwrap_or(usize::MAX);
        self.entries
            .iter()
            .skip(self.entries.len().saturating_sub(unseen))
    }

    /// Events from oldest to newest.
    pub fn iter(&self) -> impl DoubleEndedIterator<Item = &EventEntry> + ExactSizeIterator {
        self.entries.iter()
    }

    /// How many events are held.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether the log is empty.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drops_the_oldest_when_full() {
        let mut log = EventLog::default();
        for index in 0..EVENT_LOG_CAPACITY + 3 {
            log.push(
                Duration::from_secs(index as u64),
                Severity::Info,
                format!("event {index}"),
            );
        }
        assert_eq!(log.len(), EVENT_LOG_CAPACITY);
        assert_eq!(log.iter().next().map(|e| e.text.as_str()), Some("event 3"));
        assert_eq!(
            log.iter().next_back().map(|e| e.text.clone()),
            Some(format!("event {}", EVENT_LOG_CAPACITY + 2))
        );
    }

    #[test]
    fn since_gives_what_a_reader_has_not_seen() {
        let mut log = EventLog::default();
        log.push(Duration::ZERO, Severity::Info, "first");
        let seen = log.total();
        assert_eq!(log.since(seen).count(), 0);
        log.push(Duration::ZERO, Severity::Warning, "second");
        log.push(Duration::ZERO, Severity::Critical, "third");
        let new: Vec<&str> = log.since(seen).map(|entry| entry.text.as_str()).collect();
        assert_eq!(new, ["second", "third"]);
        for index in 0..EVENT_LOG_CAPACITY * 2 {
            log.push(Duration::ZERO, Severity::Info, format!("flood {index}"));
        }
        assert_eq!(
            log.since(seen).count(),
            EVENT_LOG_CAPACITY,
            "only what is still held"
        );
        assert_eq!(log.since(log.total()).count(), 0);
    }
}
