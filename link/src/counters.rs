//! Per-link counters of input that was dropped. Every category of bad input named in the link's promises
//! has its own counter, so the operator sees what was refused and why; none of it changes any state.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use protocol::wire::WireError;

/// Counters shared between a link's tasks (atomic, never blocking).
#[derive(Debug, Default)]
pub struct DropCounters {
    garbage: AtomicU64,
    truncated: AtomicU64,
    oversized: AtomicU64,
    wrong_version: AtomicU64,
    replayed: AtomicU64,
    unauthenticated: Arc<AtomicU64>,
    refused_control: AtomicU64,
}

/// A snapshot of [`DropCounters`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DropCounts {
    /// Undecodable bodies (unknown variants, bad varints, trailing bytes).
    pub garbage: u64,
    /// Inputs that ended too early (empty, or a prefix of a message).
    pub truncated: u64,
    /// Inputs beyond their kind's size bound.
    pub oversized: u64,
    /// Inputs whose wire version byte is not ours.
    pub wrong_version: u64,
    /// Datagrams or replies older than the newest one seen.
    pub replayed: u64,
    /// Peers refused because their certificate is not pinned.
    pub unauthenticated: u64,
    /// Commands or corrections refused because the handshake did not agree.
    pub refused_control: u64,
}

impl DropCounts {
    /// Every dropped input, summed.
    pub fn total(&self) -> u64 {
        self.garbage
            + self.truncated
            + self.oversized
            + self.wrong_version
            + self.replayed
            + self.unauthenticated
            + self.refused_control
    }
}

impl DropCounters {
    /// Count a decoding failure under its category.
    pub fn wire_error(&self, error: &WireError) {
        let counter = match error {
            WireError::Empty { .. } => &self.truncated,
            WireError::Malformed { reason, .. } if reason.contains("end of") => &self.truncated,
            WireError::Malformed { .. } | WireError::TrailingBytes { .. } | WireError::Encode { .. } => {
                &self.garbage
            }
            WireError::Oversized { .. } => &self.oversized,
            WireError::WrongVersion { .. } => &self.wrong_version,
        };
        counter.fetch_add(1, Ordering::Relaxed);
    }

    /// Count a replayed or stale input.
    pub fn replayed(&self) {
        self.replayed.fetch_add(1, Ordering::Relaxed);
    }

    /// Count control refused on a mismatched handshake.
    pub fn refused_control(&self) {
        self.refused_control.fetch_add(1, Ordering::Relaxed);
    }

    /// The counter the certificate verifier increments.
    pub fn unauthenticated_counter(&self) -> Arc<AtomicU64> {
        Arc::clone(&self.unauthenticated)
    }

    /// A snapshot.
    pub fn snapshot(&self) -> DropCounts {
        let load = |counter: &AtomicU64| counter.load(Ordering::Relaxed);
        DropCounts {
            garbage: load(&self.garbage),
            truncated: load(&self.truncated),
            oversized: load(&self.oversized),
            wrong_version: load(&self.wrong_version),
            replayed: load(&self.replayed),
            unauthenticated: load(&self.unauthenticated),
            refused_control: load(&self.refused_control),
        }
    }
}
