//! The live walk request from the station (`StationDatagram::WalkVelocity`): newest sequence wins, each is
//! valid for the time it states (at most [`protocol::MAXIMUM_WALK_REQUEST_VALIDITY_MS`]), then decays
//! linearly to zero over [`DECAY`], exactly like the live corrections ([`super::correction`]). Values
//! outside [`protocol::WALK_VELOCITY_LIMITS`] are clamped, non-finite ones dropped.
//!
//! Before the first request of a walk there is none ([`LiveWalkRequest::at`] is `None`) and the gait walks
//! its own straight cruise; once the station has steered, a request that stopped arriving stops the robot
//! (it steps in place) until the next walk starts without one.

use std::time::Duration;

use protocol::{MAXIMUM_WALK_REQUEST_VALIDITY_MS, WALK_VELOCITY_LIMITS, WalkVelocity};

/// How long an expired request takes to fade to zero.
pub const DECAY: Duration = Duration::from_millis(200);

/// Why a walk request was not taken as it was.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum WalkRequestIssue {
    /// Sequence not newer than the last one accepted.
    #[error("walk request sequence {sequence} is not newer than {last}: dropped")]
    Stale {
        /// The datagram's sequence.
        sequence: u64,
        /// The last accepted.
        last: u64,
    },
    /// A value was NaN or infinite.
    #[error(
        "walk request (forward {} m/s, left {} m/s, turn {} rad/s) is not finite: dropped",
        velocity.forward, velocity.left, velocity.turn
    )]
    NotFinite {
        /// The values.
        velocity: WalkVelocity,
    },
    /// A value was outside the limits; the request was clamped and used.
    #[error(
        "walk request (forward {} m/s, left {} m/s, turn {} rad/s) is outside the limits \
         (forward {:?} m/s, left {:?} m/s, turn {:?} rad/s): clamped",
        velocity.forward, velocity.left, velocity.turn,
        WALK_VELOCITY_LIMITS.forward, WALK_VELOCITY_LIMITS.left, WALK_VELOCITY_LIMITS.turn
    )]
    Clamped {
        /// The values as received.
        velocity: WalkVelocity,
    },
}

/// The walk request in force.
#[derive(Debug, Clone, Default)]
pub struct LiveWalkRequest {
    value: Option<WalkVelocity>,
    expires: Duration,
    last_sequence: Option<u64>,
}

impl LiveWalkRequest {
    /// Offer a datagram's request at `now`. Returns whether it was taken (clamped ones are) and what was
    /// wrong with it.
    pub fn offer(
        &mut self,
        now: Duration,
        sequence: u64,
        velocity: WalkVelocity,
        valid_for: Duration,
    ) -> (bool, Option<WalkRequestIssue>) {
        if let Some(last) = self.last_sequence
            && sequence <= last
        {
            return (false, Some(WalkRequestIssue::Stale { sequence, last }));
        }
        if !velocity.is_finite() {
            return (false, Some(WalkRequestIssue::NotFinite { velocity }));
        }
        let clamped = velocity.clamped(&WALK_VELOCITY_LIMITS);
        self.last_sequence = Some(sequence);
        self.value = Some(clamped);
        let longest = Duration::from_millis(u64::from(MAXIMUM_WALK_REQUEST_VALIDITY_MS));
        self.expires = now + valid_for.min(longest);
        let issue = (clamped != velocity).then_some(WalkRequestIssue::Clamped { velocity });
        (true, issue)
    }

    /// A new connection numbers from scratch: forget the sequence, and stop at once (a request of zero) if
    /// the old connection was steering.
    pub fn reset(&mut self) {
        self.last_sequence = None;
        if self.value.is_some() {
            self.value = Some(WalkVelocity::ZERO);
        }
    }

    /// A walk starts: a request that has fully decayed is forgotten, so the walk cruises until the
    /// station steers again.
    pub fn walk_started(&mut self, now: Duration) {
        if now > self.expires + DECAY {
            self.value = None;
        }
    }

    /// The request in force at `now`: as received until it expires, then fading to zero over [`DECAY`].
    /// `None` if nobody has steered.
    pub fn at(&self, now: Duration) -> Option<WalkVelocity> {
        let value = self.value?;
        if now <= self.expires {
            return Some(value);
        }
        let faded = now.saturating_sub(self.expires).as_secs_f32() / DECAY.as_secs_f32();
        let scale = (1.0 - faded).max(0.0);
        Some(WalkVelocity {
            forward: value.forward * scale,
            left: value.left * scale,
            turn: value.turn * scale,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ahead(forward: f32) -> WalkVelocity {
        WalkVelocity {
            forward,
            ..WalkVelocity::ZERO
        }
    }

    #[test]
    fn expired_requests_decay_to_zero_and_nobody_steering_is_none() {
        let mut live = LiveWalkRequest::default();
        assert_eq!(live.at(Duration::ZERO), None);
        assert!(
            live.offer(Duration::ZERO, 1, ahead(0.1), Duration::from_millis(100))
                .0
        );
        assert_eq!(live.at(Duration::from_millis(100)), Some(ahead(0.1)));
        let halfway = live.at(Duration::from_millis(200)).map(|v| v.forward);
        assert!(halfway.is_some_and(|v| (v - 0.05).abs() < 1e-6), "{halfway:?}");
        assert_eq!(live.at(Duration::from_millis(300)), Some(WalkVelocity::ZERO));
        // A walk started after the request faded cruises again.
        live.walk_started(Duration::from_millis(301));
        assert_eq!(live.at(Duration::from_millis(301)), None);
    }

    #[test]
    fn old_sequences_and_nan_are_dropped_big_values_clamped_and_a_new_connection_stops() {
        let mut live = LiveWalkRequest::default();
        live.offer(Duration::ZERO, 5, ahead(0.1), Duration::from_secs(5));
        let (taken, issue) = live.offer(Duration::ZERO, 5, ahead(0.05), Duration::from_secs(1));
        assert!(!taken && matches!(issue, Some(WalkRequestIssue::Stale { sequence: 5, last: 5 })));
        let (taken, issue) = live.offer(Duration::ZERO, 6, ahead(f32::NAN), Duration::from_secs(1));
        assert!(!taken && matches!(issue, Some(WalkRequestIssue::NotFinite { .. })));
        assert_eq!(live.at(Duration::ZERO), Some(ahead(0.1)));
        // Validity is capped at a second, whatever the station claims.
        assert_eq!(live.at(Duration::from_millis(1300)), Some(WalkVelocity::ZERO));
        let (taken, issue) = live.offer(Duration::ZERO, 7, ahead(5.0), Duration::from_secs(1));
        assert!(taken && matches!(issue, Some(WalkRequestIssue::Clamped { .. })));
        assert_eq!(
            live.at(Duration::ZERO),
            Some(ahead(WALK_VELOCITY_LIMITS.forward[1]))
        );
        let message = issue.map(|issue| issue.to_string()).unwrap_or_default();
        assert!(
            message.contains("forward 5 m/s") && message.contains("clamped"),
            "{message}"
        );
        live.reset();
        assert_eq!(live.at(Duration::ZERO), Some(WalkVelocity::ZERO));
        assert!(
            live.offer(Duration::ZERO, 1, ahead(0.05), Duration::from_secs(1))
                .0
        );
    }
}
