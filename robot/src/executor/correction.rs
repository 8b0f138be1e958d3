//! Live corrections from the station: newest sequence wins, each is valid for the time it states, then
//! decays linearly to zero, and anything not finite or beyond bounds is refused or clamped.

use std::time::Duration;

use protocol::HipCorrection;

/// The largest hip offset a live correction may ask for, rad (about 17°).
pub const MAXIMUM_LIVE_CORRECTION: f32 = 0.3;

/// The longest validity a correction may claim: a station that says "valid for an hour" gets a second.
pub const MAXIMUM_VALIDITY: Duration = Duration::from_secs(1);

/// How long an expired correction takes to fade to zero.
pub const DECAY: Duration = Duration::from_millis(200);

/// Why a correction datagram was not taken as it was.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum CorrectionIssue {
    /// Sequence not newer than the last one accepted.
    #[error("correction sequence {sequence} is not newer than {last}: dropped")]
    Stale {
        /// The datagram's sequence.
        sequence: u64,
        /// The last accepted.
        last: u64,
    },
    /// A value was NaN or infinite.
    #[error("correction {correction:?} is not finite: dropped")]
    NotFinite {
        /// The values.
        correction: HipCorrection,
    },
    /// A value exceeded [`MAXIMUM_LIVE_CORRECTION`]; the correction was clamped and used.
    #[error("correction {correction:?} exceeds ±{MAXIMUM_LIVE_CORRECTION} rad: clamped")]
    Clamped {
        /// The values as received.
        correction: HipCorrection,
    },
}

/// The live correction currently in force.
#[derive(Debug, Clone, Default)]
pub struct LiveCorrection {
    value: HipCorrection,
    expires: Duration,
    last_sequence: Option<u64>,
}

impl LiveCorrection {
    /// Offer a datagram's correction at `now`. Returns whether it was taken (clamped ones are taken) and
    /// what was wrong with it.
    pub fn offer(
        &mut self,
        now: Duration,
        sequence: u64,
        correction: HipCorrection,
        valid_for: Duration,
    ) -> (bool, Option<CorrectionIssue>) {
        if let Some(last) = self.last_sequence
            && sequence <= last
        {
            return (false, Some(CorrectionIssue::Stale { sequence, last }));
        }
        if !correction.is_finite() {
            return (false, Some(CorrectionIssue::NotFinite { correction }));
        }
        let bound = |value: f32| value.clamp(-MAXIMUM_LIVE_CORRECTION, MAXIMUM_LIVE_CORRECTION);
        let clamped = HipCorrection {
            left_roll: bound(correction.left_roll),
            left_pitch: bound(correction.left_pitch),
            right_roll: bound(correction.right_roll),
            right_pitch: bound(correction.right_pitch),
        };
        self.last_sequence = Some(sequence);
        self.value = clamped;
        self.expires = now + valid_for.min(MAXIMUM_VALIDITY);
        let issue = (clamped != correction).then_some(CorrectionIssue::Clamped { correction });
        (true, issue)
    }

    /// Forget the sequence (a new connection numbers from scratch) and the value.
    pub fn reset(&mut self) {
        *self = LiveCorrection::default();
    }

    /// The correction in force at `now`: as received until it expires, then fading to zero over [`DECAY`].
    pub fn at(&self, now: Duration) -> HipCorrection {
        if now <= self.expires {
            return self.value;
        }
        let faded = now.saturating_sub(self.expires).as_secs_f32() / DECAY.as_secs_f32();
        let scale = (1.0 - faded).max(0.0);
        HipCorrection {
            left_roll: self.value.left_roll * scale,
            left_pitch: self.value.left_pitch * scale,
            right_roll: self.value.right_roll * scale,
            right_pitch: self.value.right_pitch * scale,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tilt(value: f32) -> HipCorrection {
        HipCorrection {
            left_roll: value,
            ..HipCorrection::default()
        }
    }

    #[test]
    fn expired_corrections_decay_to_zero() {
        let mut live = LiveCorrection::default();
        assert!(
            live.offer(Duration::ZERO, 1, tilt(0.1), Duration::from_millis(100))
                .0
        );
        assert_eq!(live.at(Duration::from_millis(100)), tilt(0.1));
        let halfway = live.at(Duration::from_millis(200)).left_roll;
        assert!((halfway - 0.05).abs() < 1e-6, "{halfway}");
        assert_eq!(live.at(Duration::from_millis(300)), HipCorrection::default());
    }

    #[test]
    fn old_sequences_and_nan_are_dropped_and_big_values_clamped() {
        let mut live = LiveCorrection::default();
        live.offer(Duration::ZERO, 5, tilt(0.1), Duration::from_secs(1));
        let (taken, issue) = live.offer(Duration::ZERO, 5, tilt(0.2), Duration::from_secs(1));
        assert!(!taken);
        assert!(matches!(
            issue,
            Some(CorrectionIssue::Stale { sequence: 5, last: 5 })
        ));
        let (taken, _) = live.offer(Duration::ZERO, 6, tilt(f32::NAN), Duration::from_secs(1));
        assert!(!taken);
        assert_eq!(live.at(Duration::ZERO), tilt(0.1));
        let (taken, issue) = live.offer(Duration::ZERO, 7, tilt(5.0), Duration::from_secs(1));
        assert!(taken && matches!(issue, Some(CorrectionIssue::Clamped { .. })));
        assert_eq!(live.at(Duration::ZERO), tilt(MAXIMUM_LIVE_CORRECTION));
    }
}
