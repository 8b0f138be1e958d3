//! What keeps a session's time: a virtual clock that jumps one cycle per call (lockstep: as fast as the
//! machine allows, and bit-for-bit repeatable), or the wall clock, which waits for each cycle's deadline.

use std::time::{Duration, Instant};

use super::CYCLE;

/// When each cycle starts.
pub trait Clock {
    /// Wait (or not) for the next cycle to start and return its session time.
    fn start_cycle(&mut self) -> Duration;
    /// The session time of the next cycle.
    fn next(&self) -> Duration;
}

/// Session time advanced by one cycle per call, from zero; never waits.
#[derive(Debug, Clone, Default)]
pub struct VirtualClock {
    next: Duration,
}

impl Clock for VirtualClock {
    fn start_cycle(&mut self) -> Duration {
        let now = self.next;
        self.next += CYCLE;
        now
    }

    fn next(&self) -> Duration {
        self.next
    }
}

/// The wall clock: cycles start every [`CYCLE`] after the first. A cycle whose deadline has passed starts
/// at once and the schedule restarts from it, so a stall is not followed by a burst of catch-up cycles.
#[derive(Debug, Clone)]
pub struct WallClock {
    started: Instant,
    deadline: Option<Instant>,
    late_cycles: u64,
}

impl WallClock {
    /// A clock whose session time starts now.
    pub fn start() -> Self {
        WallClock {
            started: Instant::now(),
            deadline: None,
            late_cycles: 0,
        }
    }

    /// When session time was zero.
    pub fn started(&self) -> Instant {
        self.started
    }

    /// Cycles that started after their deadline had passed by more than a cycle.
    pub fn late_cycles(&self) -> u64 {
        self.late_cycles
    }
}

impl Clock for WallClock {
    fn start_cycle(&mut self) -> Duration {
        let now = Instant::now();
        let deadline = self.deadline.unwrap_or(now);
        let start = if deadline > now {
            std::thread::sleep(deadline - now);
            deadline
        } else {
            if now.duration_since(deadline) > CYCLE {
                self.late_cycles += 1;
            }
            now
        };
        self.deadline = Some(start + CYCLE);
        start.duration_since(self.started)
    }

    fn next(&self) -> Duration {
        self.deadline
            .map_or(Duration::ZERO, |deadline| deadline.duration_since(self.started))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_virtual_clock_advances_one_cycle_per_call() {
        let mut clock = VirtualClock::default();
        assert_eq!(clock.start_cycle(), Duration::ZERO);
        assert_eq!(clock.start_cycle(), CYCLE);
        assert_eq!(clock.next(), CYCLE * 2);
    }

    #[test]
    fn the_wall_clock_waits_for_each_deadline_and_restarts_after_a_stall() {
        let mut clock = WallClock::start();
        let first = clock.start_cycle();
        let second = clock.start_cycle();
        assert!(second >= first + CYCLE, "{first:?} then {second:?}");
        std::thread::sleep(CYCLE * 4);
        let _late = clock.start_cycle();
        assert_eq!(clock.late_cycles(), 1);
        let resumed = clock.start_cycle();
        assert!(resumed >= second + CYCLE * 5);
    }
}
