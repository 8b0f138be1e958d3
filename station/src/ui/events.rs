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
}
