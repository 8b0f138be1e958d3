//! Log clocks: where `log_time` comes from, and how robot sample times map onto the station clock.
//!
//! Live sessions use [`MonotonicClock`]: Unix nanoseconds read once at start, then advanced by a monotonic
//! clock, so a wall-clock step (NTP) never makes log times jump backwards. Lockstep runs use
//! [`VirtualClock`], which starts at a fixed epoch and advances only when told, so two runs with the same
//! seed write identical times. Both produce epoch-based times: a file never mixes zero-based and epoch
//! times.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant, SystemTime, UNIX_EPOCH};

/// 2026-01-01T00:00:00Z in Unix nanoseconds: the start of every virtual (lockstep) clock.
pub const FIXED_EPOCH_UNIX_NS: u64 = 1_767_225_600_000_000_000;

/// The earliest log time the recorder accepts (2000-01-01T00:00:00Z): anything earlier is a zero-based
/// time that slipped in, which would wreck every time axis in the file.
pub const EARLIEST_VALID_UNIX_NS: u64 = 946_684_800_000_000_000;

/// A source of station time in Unix nanoseconds.
pub trait LogClock: Send + Sync {
    /// The current station time, Unix nanoseconds.
    fn now_unix_ns(&self) -> u64;
}

/// Wall-clock anchor plus a monotonic clock: live and loopback sessions.
#[derive(Debug, Clone, Copy)]
pub struct MonotonicClock {
    anchor_unix_ns: u64,
    anchor_instant: Instant,
}

impl MonotonicClock {
    /// Anchor to the wall clock now.
    pub fn new() -> Self {
        let anchor_unix_ns = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map(duration_ns)
            .unwrap_or(FIXED_EPOCH_UNIX_NS);
        MonotonicClock {
            anchor_unix_ns,
            anchor_instant: Instant::now(),
        }
    }
}

impl Default for MonotonicClock {
    fn default() -> Self {
        Self::new()
    }
}

impl LogClock for MonotonicClock {
    fn now_unix_ns(&self) -> u64 {
        self.anchor_unix_ns
            .saturating_add(duration_ns(self.anchor_instant.elapsed()))
    }
}

/// A clock that moves only when told: lockstep runs and tests. Clones share the same time.
#[derive(Debug, Clone)]
pub struct VirtualClock {
    epoch_unix_ns: u64,
    elapsed_ns: Arc<AtomicU64>,
}

impl VirtualClock {
    /// Start at [`FIXED_EPOCH_UNIX_NS`].
    pub fn new() -> Self {
        Self::starting_at(FIXED_EPOCH_UNIX_NS)
    }

    /// Start at a given Unix time in nanoseconds.
    pub fn starting_at(epoch_unix_ns: u64) -> Self {
        VirtualClock {
            epoch_unix_ns,
            elapsed_ns: Arc::new(AtomicU64::new(0)),
        }
    }

    /// Move time forward.
    pub fn advance(&self, step: Duration) {
        self.elapsed_ns.fetch_add(duration_ns(step), Ordering::Relaxed);
    }

    /// Set the time elapsed since the epoch (lockstep: the simulation time).
    pub fn set_elapsed(&self, elapsed: Duration) {
        self.elapsed_ns.store(duration_ns(elapsed), Ordering::Relaxed);
    }

    /// Time elapsed since the epoch.
    pub fn elapsed(&self) -> Duration {
        Duration::from_nanos(self.elapsed_ns.load(Ordering::Relaxed))
    }
}

impl Default for VirtualClock {
    fn default() -> Self {
        Self::new()
    }
}

impl LogClock for VirtualClock {
    fn now_unix_ns(&self) -> u64 {
        self.epoch_unix_ns
            .saturating_add(self.elapsed_ns.load(Ordering::Relaxed))
    }
}

impl<C: LogClock + ?Sized> LogClock for Arc<C> {
    fn now_unix_ns(&self) -> u64 {
        (**self).now_unix_ns()
    }
}

/// Maps robot sample times (nanoseconds since the agent started) onto the station clock.
///
/// The offset is the smallest `receive − robot` seen so far: the frame that arrived with the least delay
/// bounds the true offset best, and a late frame can only make the difference larger. So a publish time is
/// never after its receive time and never jitters with the link.
#[derive(Debug, Clone, Copy, Default)]
pub struct PublishTimeMapper {
    offset_ns: Option<i128>,
}

impl PublishTimeMapper {
    /// No frames seen yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Observe a frame's robot time and its receive time, and return its publish time on the station clock.
    pub fn map(&mut self, robot_time_ns: u64, receive_unix_ns: u64) -> u64 {
        let observed = i128::from(receive_unix_ns) - i128::from(robot_time_ns);
        let offset = match self.offset_ns {
            Some(offset) if offset <= observed => offset,
            _ => observed,
        };
        self.offset_ns = Some(offset);
        let mapped = i128::from(robot_time_ns) + offset;
        u64::try_from(mapped.clamp(0, i128::from(receive_unix_ns))).unwrap_or(receive_unix_ns)
    }
}

/// A duration in nanoseconds, saturating at `u64::MAX` (584 years).
pub fn duration_ns(duration: Duration) -> u64 {
    u64::try_from(duration.as_nanos()).unwrap_or(u64::MAX)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn monotonic_clock_is_epoch_based_and_never_goes_back() {
        let clock = MonotonicClock::new();
        let first = clock.now_unix_ns();
        let second = clock.now_unix_ns();
        assert!(first > EARLIEST_VALID_UNIX_NS);
        assert!(second >= first);
    }

    #[test]
    fn virtual_clock_moves_only_when_told_and_clones_share_time() {
        let clock = VirtualClock::new();
        let shared = clock.clone();
        assert_eq!(clock.now_unix_ns(), FIXED_EPOCH_UNIX_NS);
        shared.advance(Duration::from_millis(12));
        assert_eq!(clock.now_unix_ns(), FIXED_EPOCH_UNIX_NS + 12_000_000);
        clock.set_elapsed(Duration::from_secs(1));
        assert_eq!(shared.elapsed(), Duration::from_secs(1));
    }

    #[test]
    fn publish_times_use_the_least_delayed_frame() {
        let mut mapper = PublishTimeMapper::new();
        // Frame 1 arrives 5 ms after it was sampled, frame 2 only 2 ms after.
        assert_eq!(mapper.map(1_000, 10_005), 10_005);
        assert_eq!(mapper.map(2_000, 11_002), 11_002);
        // Frame 3 is late (9 ms): its publish time keeps the 2 ms offset, before its receive time.
        assert_eq!(mapper.map(3_000, 12_009), 12_002);
    }
}
