//! Scoring an online run phase by phase: how often the per-phase estimate and the decision were right,
//! how long the decision took to follow a terrain change, and how often it switched when nothing changed.

use serde::{Deserialize, Serialize};

use crate::tdsm::Terrain;

/// One classified phase of an online run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct OnlinePhase {
    /// Ground truth.
    pub actual: Terrain,
    /// The phase's own classification.
    pub estimate: Terrain,
    /// The decision after the phase.
    pub decision: Terrain,
}

/// Scores of an online run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OnlineScore {
    /// Phases scored.
    pub phases: u64,
    /// Phases whose own classification was right.
    pub estimates_correct: u64,
    /// Phases after which the decision was right.
    pub decisions_correct: u64,
    /// Decision changes.
    pub switches: u64,
    /// Decision changes to a terrain other than the actual one.
    pub false_switches: u64,
    /// For each terrain change, phases until the decision matched it (from the first phase on the new
    /// terrain, which counts as 1); changes never followed are left out and counted in `missed`.
    pub detection_delays: Vec<u64>,
    /// Terrain changes the decision never followed before the next change or the end.
    pub missed: u64,
}

/// Ground truth as the scorer uses it: runs of fewer than `minimum_run` phases on one terrain, between
/// two phases of another, take the terrain around them. The torso sways back and forth across a slope's
/// edge for a while before it is over the new slope for good; those flickers are not terrain changes the
/// decision could or should follow, and counting them would inflate both the changes and the false
/// switches. The first phase of the lasting run is where the change is counted.
pub fn debounce_truth(phases: &mut [OnlinePhase], minimum_run: usize) {
    let mut start = 0;
    while start < phases.len() {
        let terrain = phases[start].actual;
        let end = phases[start..]
            .iter()
            .position(|phase| phase.actual != terrain)
            .map_or(phases.len(), |offset| start + offset);
        let short = end - start < minimum_run;
        if short && start > 0 && end < phases.len() && phases[start - 1].actual == phases[end].actual {
            let around = phases[start - 1].actual;
            for phase in &mut phases[start..end] {
                phase.actual = around;
            }
            // The merged run continues the one before; look at it again from its start.
            start = phases[..start]
                .iter()
                .rposition(|phase| phase.actual != around)
                .map_or(0, |index| index + 1);
        } else {
            start = end;
        }
    }
}

impl OnlineScore {
    /// Score a run.
    pub fn of(phases: &[OnlinePhase]) -> OnlineScore {
        let mut score = OnlineScore::default();
        let mut previous_decision = None;
        let mut pending_change: Option<u64> = None;
        let mut previous_actual = None;
        for phase in phases {
            score.phases += 1;
            score.estimates_correct += u64::from(phase.estimate == phase.actual);
            score.decisions_correct += u64::from(phase.decision == phase.actual);
            if previous_actual.is_some_and(|actual| actual != phase.actual) {
                if pending_change.is_some() {
                    score.missed += 1;
                }
                pending_change = Some(0);
            }
            if let Some(waited) = pending_change.as_mut() {
                *waited += 1;
                if phase.decision == phase.actual {
                    score.detection_delays.push(*waited);
                    pending_change = None;
                }
            }
            if previous_decision.is_some_and(|decision| decision != phase.decision) {
                score.switches += 1;
                score.false_switches += u64::from(phase.decision != phase.actual);
            }
            previous_decision = Some(phase.decision);
            previous_actual = Some(phase.actual);
        }
        score.missed += u64::from(pending_change.is_some());
        score
    }

    /// Fraction of phases whose own classification was right.
    pub fn estimate_rate(&self) -> f64 {
        if self.phases == 0 {
            0.0
        } else {
            self.estimates_correct as f64 / self.phases as f64
        }
    }

    /// Median detection delay in phases, if any change was followed.
    pub fn median_delay(&self) -> Option<u64> {
        let mut delays = self.detection_delays.clone();
        delays.sort_unstable();
        delays.get(delays.len() / 2).copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn phase(actual: Terrain, estimate: Terrain, decision: Terrain) -> OnlinePhase {
        OnlinePhase {
            actual,
            estimate,
            decision,
        }
    }

    #[test]
    fn short_flickers_of_the_truth_take_the_terrain_around_them() {
        use Terrain::{Flat, Uphill};
        let actual = [
            Flat, Flat, Uphill, Flat, Uphill, Uphill, Flat, Uphill, Uphill, Uphill, Uphill,
        ];
        let mut run: Vec<OnlinePhase> = actual
            .iter()
            .map(|&terrain| phase(terrain, terrain, terrain))
            .collect();
        debounce_truth(&mut run, 3);
        let debounced: Vec<Terrain> = run.iter().map(|phase| phase.actual).collect();
        assert_eq!(
            debounced,
            [
                Flat, Flat, Flat, Flat, Flat, Flat, Flat, Uphill, Uphill, Uphill, Uphill
            ]
        );
        // A short run at either end is kept: nothing says it was a flicker.
        let mut edges = vec![
            phase(Uphill, Uphill, Uphill),
            phase(Flat, Flat, Flat),
            phase(Flat, Flat, Flat),
        ];
        debounce_truth(&mut edges, 3);
        assert_eq!(edges[0].actual, Uphill);
    }

    #[test]
    fn delays_false_switches_and_rates() {
        use Terrain::{Flat, Uphill};
        let run = [
            phase(Flat, Flat, Flat),
            phase(Flat, Uphill, Uphill), // a false switch
            phase(Flat, Flat, Flat),     // and back
            phase(Uphill, Uphill, Flat), // change: 1st phase on the slope
            phase(Uphill, Uphill, Uphill),
            phase(Uphill, Uphill, Uphill),
        ];
        let score = OnlineScore::of(&run);
        assert_eq!(score.phases, 6);
        assert_eq!(score.estimates_correct, 5);
        assert_eq!(score.switches, 3);
        assert_eq!(score.false_switches, 1);
        assert_eq!(score.detection_delays, vec![2]);
        assert_eq!(score.median_delay(), Some(2));
        assert_eq!(score.missed, 0);
    }
}
