//! Link health on the station side, pure and on an explicit clock: "link lost" after a short silence and
//! cleared by the next datagram, round-trip times from heartbeat echoes, frame loss from sequence gaps,
//! frame rate, and the robot-clock offset from the lowest-RTT exchanges.

use std::collections::VecDeque;
use std::time::Duration;

/// Silence after which the link is reported lost. Below 1 s so that an operator polling a few times a
/// second sees "link lost" within 1 s of the last datagram.
pub const LOST_AFTER: Duration = Duration::from_millis(700);

// A minute of round trips at the body rate (83 Hz), so the loopback bench sees every sample.
const RTT_SAMPLES: usize = 8192;
const SEQUENCE_SAMPLES: usize = 512;
const CLOCK_SAMPLES: usize = 64;
const RATE_WINDOW: Duration = Duration::from_secs(1);

/// Whether the agent is being heard.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LinkState {
    /// Nothing received yet.
    #[default]
    Waiting,
    /// Datagrams arrive.
    Up,
    /// Nothing for [`LOST_AFTER`].
    Lost,
}

/// Round-trip time summary.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RoundTrip {
    /// Smallest.
    pub minimum: Duration,
    /// Median.
    pub median: Duration,
    /// 99th percentile.
    pub p99: Duration,
    /// Samples summarised.
    pub samples: usize,
}

/// The robot clock relative to the station's monotonic clock.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RobotClock {
    /// Robot time minus station time, nanoseconds.
    pub offset_ns: i64,
    /// How far the true offset may be from `offset_ns`.
    pub uncertainty: Duration,
}

impl RobotClock {
    /// The robot time, in nanoseconds, at station time `station_time`, at the earliest it could be. An
    /// expiry set from it has passed on the robot by the time `station_time` has passed at the station.
    pub fn earliest_robot_time_ns(&self, station_time: Duration) -> u64 {
        let station_ns = i128::try_from(station_time.as_nanos()).unwrap_or(i128::MAX);
        let uncertainty_ns = i128::try_from(self.uncertainty.as_nanos()).unwrap_or(i128::MAX);
        let robot = station_ns
            .saturating_add(i128::from(self.offset_ns))
            .saturating_sub(uncertainty_ns);
        u64::try_from(robot.max(0)).unwrap_or(u64::MAX)
    }
}

/// A snapshot of the link's health.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HealthSnapshot {
    /// Up, lost or waiting.
    pub state: LinkState,
    /// From heartbeat echoes; `None` before the first echo.
    pub round_trip: Option<RoundTrip>,
    /// Sensor frames missing from the recent sequence range, percent.
    pub frame_loss_percent: f64,
    /// Heartbeats sent without an echo, percent (recent echoes may still be in flight).
    pub heartbeat_loss_percent: f64,
    /// Sensor frames received in the last second.
    pub frame_rate_hz: f64,
    /// Since the last sensor frame.
    pub since_last_frame: Option<Duration>,
    /// Robot clock minus station clock, ns, from the lowest-RTT exchange.
    pub robot_clock_offset_ns: Option<i64>,
    /// Sensor frames received in total.
    pub frames_received: u64,
}

/// The health tracker. Times are the station's monotonic clock.
#[derive(Debug, Clone, Default)]
pub struct LinkHealth {
    last_heard: Option<Duration>,
    last_frame: Option<Duration>,
    frame_times: VecDeque<Duration>,
    sequences: VecDeque<u64>,
    round_trips: VecDeque<Duration>,
    clock_samples: VecDeque<(Duration, i64)>,
    heartbeats_sent: u64,
    echoes_received: u64,
    frames_received: u64,
}

fn nanoseconds(time: Duration) -> i64 {
    i64::try_from(time.as_nanos()).unwrap_or(i64::MAX)
}

fn push_bounded<T>(queue: &mut VecDeque<T>, value: T, capacity: usize) {
    if queue.len() == capacity {
        queue.pop_front();
    }
    queue.push_back(value);
}

impl LinkHealth {
    /// A sensor frame with `sequence` arrived at `now`.
    pub fn frame(&mut self, now: Duration, sequence: u64) {
        self.last_heard = Some(now);
        self.last_frame = Some(now);
        self.frames_received += 1;
        push_bounded(&mut self.frame_times, now, 4 * 128);
        push_bounded(&mut self.sequences, sequence, SEQUENCE_SAMPLES);
    }

    /// A heartbeat was sent.
    pub fn heartbeat_sent(&mut self) {
        self.heartbeats_sent += 1;
    }

    /// A heartbeat sent at `sent` (station clock) came back at `now`, stamped `robot_time` by the agent.
    pub fn echo(&mut self, now: Duration, sent: Duration, robot_time: Duration) {
        self.last_heard = Some(now);
        self.echoes_received += 1;
        let round_trip = now.saturating_sub(sent);
        push_bounded(&mut self.round_trips, round_trip, RTT_SAMPLES);
        // The agent stamped the echo about half a round trip after we sent it.
        let midpoint = sent + round_trip / 2;
        let offset = nanoseconds(robot_time) - nanoseconds(midpoint);
        push_bounded(&mut self.clock_samples, (round_trip, offset), CLOCK_SAMPLES);
    }

    /// The robot clock as seen from the station's: the offset from the fastest echo, whose error is at most
    /// half its round trip. `None` before the first echo of this connection.
    pub fn robot_clock(&self) -> Option<RobotClock> {
        self.clock_samples
            .iter()
            .min_by_key(|(round_trip, _)| *round_trip)
            .map(|(round_trip, offset)| RobotClock {
                offset_ns: *offset,
                uncertainty: *round_trip / 2,
            })
    }

    /// Forget sequences and clock samples: a new connection means a new agent session may number afresh.
    pub fn reconnected(&mut self) {
        self.sequences.clear();
        self.clock_samples.clear();
    }

    /// Up or lost at `now`.
    pub fn state(&self, now: Duration) -> LinkState {
        match self.last_heard {
            None => LinkState::Waiting,
            Some(heard) if now.saturating_sub(heard) >= LOST_AFTER => LinkState::Lost,
            Some(_) => LinkState::Up,
        }
    }

    /// Everything at `now`.
    pub fn snapshot(&self, now: Duration) -> HealthSnapshot {
        HealthSnapshot {
            state: self.state(now),
            round_trip: self.round_trip(),
            frame_loss_percent: self.frame_loss_percent(),
            heartbeat_loss_percent: if self.heartbeats_sent == 0 {
                0.0
            } else {
                100.0 * (1.0 - self.echoes_received as f64 / self.heartbeats_sent as f64).max(0.0)
            },
            frame_rate_hz: self
                .frame_times
                .iter()
                .filter(|time| now.saturating_sub(**time) < RATE_WINDOW)
                .count() as f64
                / RATE_WINDOW.as_secs_f64(),
            since_last_frame: self.last_frame.map(|frame| now.saturating_sub(frame)),
            robot_clock_offset_ns: self.robot_clock().map(|clock| clock.offset_ns),
            frames_received: self.frames_received,
        }
    }

    fn round_trip(&self) -> Option<RoundTrip> {
        if self.round_trips.is_empty() {
            return None;
        }
        let mut sorted: Vec<Duration> = self.round_trips.iter().copied().collect();
        sorted.sort_unstable();
        let at = |quantile: f64| sorted[((sorted.len() - 1) as f64 * quantile).round() as usize];
        Some(RoundTrip {
            minimum: sorted[0],
            median: at(0.5),
            p99: at(0.99),
            samples: sorted.len(),
        })
    }

    fn frame_loss_percent(&self) -> f64 {
        let (Some(lowest), Some(highest)) = (self.sequences.iter().min(), self.sequences.iter().max()) else {
            return 0.0;
        };
        let span = highest - lowest + 1;
        let received = self.sequences.len() as u64;
        100.0 * span.saturating_sub(received) as f64 / span as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: Duration = Duration::from_millis(1);

    #[test]
    fn lost_within_a_second_and_cleared_by_the_next_frame() {
        let mut health = LinkHealth::default();
        assert_eq!(health.state(Duration::ZERO), LinkState::Waiting);
        health.frame(Duration::from_secs(1), 0);
        assert_eq!(health.state(Duration::from_secs(1) + 500 * MS), LinkState::Up);
        assert_eq!(health.state(Duration::from_secs(2)), LinkState::Lost);
        health.frame(Duration::from_secs(5), 1);
        assert_eq!(health.state(Duration::from_secs(5)), LinkState::Up);
    }

    #[test]
    fn statistics_follow_the_samples() {
        let mut health = LinkHealth::default();
        for index in 0..100u64 {
            let sent = Duration::from_millis(index * 100);
            health.heartbeat_sent();
            // RTT 1..=100 ms; the robot clock runs 5 s ahead.
            let round_trip = Duration::from_millis(index + 1);
            health.echo(
                sent + round_trip,
                sent,
                sent + round_trip / 2 + Duration::from_secs(5),
            );
        }
        let snapshot = health.snapshot(Duration::from_secs(10));
        let round_trip = snapshot.round_trip.expect("echoes");
        assert_eq!(round_trip.minimum, MS);
        assert_eq!(round_trip.median, Duration::from_millis(51));
        assert_eq!(round_trip.p99, Duration::from_millis(99));
        assert_eq!(snapshot.robot_clock_offset_ns, Some(5_000_000_000));
        assert_eq!(snapshot.heartbeat_loss_percent, 0.0);
        // Every other frame lost, at 83 Hz for a second.
        for sequence in (0..166u64).step_by(2) {
            health.frame(Duration::from_millis(9_000 + sequence * 6), sequence);
        }
        let snapshot = health.snapshot(Duration::from_secs(10));
        assert!(
            (snapshot.frame_loss_percent - 49.7).abs() < 1.0,
            "{}",
            snapshot.frame_loss_percent
        );
        assert!(
            (snapshot.frame_rate_hz - 83.0).abs() < 2.0,
            "{}",
            snapshot.frame_rate_hz
        );
    }
}
