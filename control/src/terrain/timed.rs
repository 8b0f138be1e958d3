//! Detection delays in slots, seconds and metres walked: the same changes [`super::OnlineScore`] counts,
//! measured from the last slot on the old terrain to the slot after which the decision matched the new
//! one. At the ordinary 0.8 s walk a slot is 50 ms, so a delay in slots says little on its own; seconds
//! and metres compare across timings.

use serde::{Deserialize, Serialize};

use super::metrics::OnlinePhase;

/// One scored slot with when and where it ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedSlot {
    /// The slot's truth, estimate and decision.
    pub phase: OnlinePhase,
    /// Time it was classified, s.
    pub time_s: f64,
    /// Distance walked by then (truth, for scoring), m.
    pub distance_m: f64,
    /// Distance walked by then by the robot's own step count, m.
    pub odometry_m: f64,
}

/// How long the decision took to follow one terrain change.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DetectionDelay {
    /// Slots, counting the first slot on the new terrain as 1 (as `OnlineScore::detection_delays`).
    pub slots: u64,
    /// Seconds from the end of the last slot on the old terrain.
    pub seconds: f64,
    /// Metres walked meanwhile (truth).
    pub metres: f64,
    /// Metres walked meanwhile by the robot's own step count.
    pub odometry_metres: f64,
}

/// Every followed change's delay, in order; changes never followed are left out (`OnlineScore::missed`
/// counts them).
pub fn detection_delays(slots: &[TimedSlot]) -> Vec<DetectionDelay> {
    let mut delays = Vec::new();
    let mut pending: Option<(usize, usize)> = None;
    for (index, slot) in slots.iter().enumerate() {
        if index > 0 && slots[index - 1].phase.actual != slot.phase.actual {
            pending = Some((index - 1, index));
        }
        if let Some((before, first)) = pending
            && slot.phase.decision == slot.phase.actual
        {
            let reference = &slots[before];
            delays.push(DetectionDelay {
                slots: (index - first + 1) as u64,
                seconds: slot.time_s - reference.time_s,
                metres: slot.distance_m - reference.distance_m,
                odometry_metres: slot.odometry_m - reference.odometry_m,
            });
            pending = None;
        }
    }
    delays
}

/// The `fraction` quantile (nearest rank, 0.5 the median as `OnlineScore::median_delay` takes it) of
/// some values; `None` when there are none or one is NaN.
pub fn quantile(values: &[f64], fraction: f64) -> Option<f64> {
    if values.is_empty() || values.iter().any(|value| value.is_nan()) {
        return None;
    }
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    let rank = ((sorted.len() as f64 * fraction.clamp(0.0, 1.0)).ceil() as usize).clamp(1, sorted.len());
    sorted.get(rank - 1).copied()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tdsm::Terrain::{self, Flat, Uphill};

    fn slot(index: usize, actual: Terrain, decision: Terrain) -> TimedSlot {
        TimedSlot {
            phase: OnlinePhase {
                actual,
                estimate: decision,
                decision,
            },
            time_s: 0.05 * index as f64,
            distance_m: 0.005 * index as f64,
            odometry_m: 0.006 * index as f64,
        }
    }

    #[test]
    fn a_delay_is_counted_in_slots_seconds_and_metres() {
        let truth = [Flat, Flat, Uphill, Uphill, Uphill, Uphill, Flat, Flat];
        let decided = [Flat, Flat, Flat, Flat, Uphill, Uphill, Uphill, Flat];
        let slots: Vec<TimedSlot> = truth
            .iter()
            .zip(decided)
            .enumerate()
            .map(|(index, (&actual, decision))| slot(index, actual, decision))
            .collect();
        let delays = detection_delays(&slots);
        assert_eq!(delays.len(), 2);
        // Change at slot 2, followed at slot 4: three slots, 3 × 50 ms after slot 1 ended.
        assert_eq!(delays[0].slots, 3);
        assert!((delays[0].seconds - 0.15).abs() < 1e-12, "{delays:?}");
        assert!((delays[0].metres - 0.015).abs() < 1e-12, "{delays:?}");
        assert!((delays[0].odometry_metres - 0.018).abs() < 1e-12, "{delays:?}");
        assert_eq!(delays[1].slots, 2);
    }

    #[test]
    fn quantiles_take_the_nearest_rank() {
        let values = [5.0, 1.0, 3.0, 2.0, 4.0];
        assert_eq!(quantile(&values, 0.5), Some(3.0));
        assert_eq!(quantile(&values, 0.9), Some(5.0));
        assert_eq!(quantile(&[], 0.5), None);
    }
}
