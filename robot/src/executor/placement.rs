//! Live foot placements from the station (`StationDatagram::FootPlacement`): the same rules as the hip
//! corrections (`super::correction`): newest sequence wins, each is valid for the time it states (at most
//! [`MAXIMUM_VALIDITY`]), then decays linearly to zero over [`DECAY`]; non-finite ones are dropped and
//! ones beyond the protocol's bounds clamped. Where the foot actually lands is decided by
//! `control::walk::placement`, which also keeps the feet apart.

use std::time::Duration;

use protocol::FootPlacement;

use super::correction::{DECAY, MAXIMUM_VALIDITY};

/// Why a placement datagram was not taken as it was.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum PlacementIssue {
    /// Sequence not newer than the last one accepted.
    #[error("foot placement sequence {sequence} is not newer than {last}: dropped")]
    Stale {
        /// The datagram's sequence.
        sequence: u64,
        /// The last accepted.
        last: u64,
    },
    /// A value was NaN or infinite.
    #[error("foot placement of {forward} m forward, {left} m left is not finite: dropped")]
    NotFinite {
        /// Forward value as received.
        forward: f32,
        /// Leftward value as received.
        left: f32,
    },
    /// Beyond the protocol's bounds; clamped and used.
    #[error("foot placement of {forward} m forward, {left} m left is beyond the bounds: clamped")]
    Clamped {
        /// Forward value as received.
        forward: f32,
        /// Leftward value as received.
        left: f32,
    },
}

/// The live foot placement currently in force.
#[derive(Debug, Clone, Default)]
pub struct LivePlacement {
    value: FootPlacement,
    expires: Duration,
    last_sequence: Option<u64>,
}

impl LivePlacement {
    /// Offer a datagram's placement at `now`. Returns whether it was taken and what was wrong with it.
    pub fn offer(
        &mut self,
        now: Duration,
        sequence: u64,
        placement: FootPlacement,
        valid_for: Duration,
    ) -> (bool, Option<PlacementIssue>) {
        if let Some(last) = self.last_sequence
            && sequence <= last
        {
            return (false, Some(PlacementIssue::Stale { sequence, last }));
        }
        let FootPlacement { forward, left } = placement;
        if !placement.is_finite() {
            return (false, Some(PlacementIssue::NotFinite { forward, left }));
        }
        let bounded = placement.bounded();
        self.last_sequence = Some(sequence);
        self.value = bounded;
        self.expires = now + valid_for.min(MAXIMUM_VALIDITY);
        let issue = (bounded != placement).then_some(PlacementIssue::Clamped { forward, left });
        (true, issue)
    }

    /// Forget the sequence and the value (a new connection).
    pub fn reset(&mut self) {
        *self = LivePlacement::default();
    }

    /// The placement in force at `now`: as received until it expires, then fading to zero over [`DECAY`].
    pub fn at(&self, now: Duration) -> FootPlacement {
        if now <= self.expires {
            return self.value;
        }
        let faded = now.saturating_sub(self.expires).as_secs_f32() / DECAY.as_secs_f32();
        let scale = (1.0 - faded).max(0.0);
        FootPlacement {
            forward: self.value.forward * scale,
            left: self.value.left * scale,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn forward(value: f32) -> FootPlacement {
        FootPlacement {
            forward: value,
            left: 0.0,
        }
    }

    #[test]
    fn placements_expire_decay_and_refuse_stale_nan_and_clamp_large() {
        let mut live = LivePlacement::default();
        let ms = Duration::from_millis;
        assert!(live.offer(Duration::ZERO, 1, forward(0.02), ms(100)).0);
        assert_eq!(live.at(ms(100)), forward(0.02));
        assert!((live.at(ms(200)).forward - 0.01).abs() < 1e-6);
        assert_eq!(live.at(ms(300)), FootPlacement::ZERO);
        let (taken, issue) = live.offer(ms(300), 1, forward(0.01), ms(100));
        assert!(!taken && matches!(issue, Some(PlacementIssue::Stale { sequence: 1, last: 1 })));
        assert!(!live.offer(ms(300), 2, forward(f32::NAN), ms(100)).0);
        let (taken, issue) = live.offer(ms(300), 3, forward(1.0), ms(100));
        assert!(taken && matches!(issue, Some(PlacementIssue::Clamped { .. })));
        assert_eq!(
            live.at(ms(300)).forward,
            protocol::placement::MAXIMUM_FORWARD_PLACEMENT
        );
    }
}
