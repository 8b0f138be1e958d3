//! Turns per-phase classifications into a terrain decision that does not flap.
//!
//! Each candidate terrain accumulates evidence against the current decision, a one-sided cumulative sum
//! of log-probability ratios (CUSUM): a phase that favours the candidate adds at most `evidence_cap`, a
//! phase that favours the current terrain takes evidence away, and nothing goes below zero. The decision
//! switches when a candidate's evidence reaches `evidence_threshold` and at least `dwell_phases` phases
//! have passed since the last switch. Because the cap is below the threshold, a single misclassified
//! phase, however confident, can never switch the gait.

use serde::{Deserialize, Serialize};

use crate::tdsm::{Classification, PerTerrain, Terrain};

/// Tuning of the decision.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DeciderConfig {
    /// Evidence (natural-log units) a candidate needs to take over.
    pub evidence_threshold: f64,
    /// Most evidence one phase can add; must be below the threshold.
    pub evidence_cap: f64,
    /// Phases after a switch during which no other switch happens.
    pub dwell_phases: u32,
    /// Probabilities are clamped to at least this before taking logs.
    pub probability_floor: f64,
    /// The decision before any phase has been seen (the gait the robot starts with).
    pub initial: Terrain,
}

impl Default for DeciderConfig {
    /// Two confident phases in a row switch (0.8 s at the paper's timing); one never does. The dwell is
    /// one period (32 phases): the agent only changes gait at a period boundary, so a shorter dwell only
    /// lets the decision flap while the feet straddle a slope's edge (8 phases did, in the simulator).
    fn default() -> Self {
        DeciderConfig {
            evidence_threshold: 8.0,
            evidence_cap: 5.0,
            dwell_phases: 32,
            probability_floor: 1e-4,
            initial: Terrain::Flat,
        }
    }
}

/// Why a decider configuration is unusable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DeciderConfigError {
    /// The cap is not positive and below the threshold.
    #[error(
        "decider `evidence_cap` is {cap} and `evidence_threshold` {threshold}: need 0 < cap < threshold so one phase never switches"
    )]
    CapNotBelowThreshold {
        /// The cap.
        cap: f64,
        /// The threshold.
        threshold: f64,
    },
    /// The floor is not in (0, 1).
    #[error("decider `probability_floor` is {floor}, expected 0 < floor < 1")]
    Floor {
        /// The floor.
        floor: f64,
    },
}

impl DeciderConfig {
    /// Check the invariants that make the no-flap guarantee hold.
    pub fn validate(&self) -> Result<(), DeciderConfigError> {
        let (cap, threshold) = (self.evidence_cap, self.evidence_threshold);
        if !(cap.is_finite() && threshold.is_finite() && cap > 0.0 && cap < threshold) {
            return Err(DeciderConfigError::CapNotBelowThreshold { cap, threshold });
        }
        let floor = self.probability_floor;
        if !(floor > 0.0 && floor < 1.0) {
            return Err(DeciderConfigError::Floor { floor });
        }
        Ok(())
    }
}

/// The terrain decision over recent phases.
#[derive(Debug, Clone)]
pub struct TerrainDecider {
    config: DeciderConfig,
    current: Terrain,
    evidence: PerTerrain<f64>,
    phases_since_switch: u32,
    switches: u64,
    skipped: u64,
}

impl TerrainDecider {
    /// A decider starting at `config.initial`.
    pub fn new(config: DeciderConfig) -> Result<TerrainDecider, DeciderConfigError> {
        config.validate()?;
        Ok(TerrainDecider {
            config,
            current: config.initial,
            evidence: PerTerrain::default(),
            // The robot has walked on its initial terrain for as long as it likes: no dwell at the start.
            phases_since_switch: config.dwell_phases,
            switches: 0,
            skipped: 0,
        })
    }

    /// The current decision.
    pub fn decision(&self) -> Terrain {
        self.current
    }

    /// Evidence each terrain has against the current decision (0 for the current one).
    pub fn evidence(&self) -> PerTerrain<f64> {
        self.evidence
    }

    /// Switches so far.
    pub fn switches(&self) -> u64 {
        self.switches
    }

    /// Phases skipped so far (no classification, e.g. a NaN in the window).
    pub fn skipped(&self) -> u64 {
        self.skipped
    }

    /// Count a phase without a classification; the evidence is left as it was.
    pub fn skip(&mut self) {
        self.skipped += 1;
        self.phases_since_switch = self.phases_since_switch.saturating_add(1);
    }

    /// Take one phase's classification. Returns the new terrain if the decision switched.
    pub fn observe(&mut self, classification: &Classification) -> Option<Terrain> {
        let floor = self.config.probability_floor;
        let probability = |terrain| classification.probabilities.get(terrain).max(floor);
        let current_probability = probability(self.current);
        let cap = self.config.evidence_cap;
        for terrain in Terrain::ALL {
            let updated = if terrain == self.current {
                0.0
            } else {
                let ratio = (probability(terrain) / current_probability).ln().clamp(-cap, cap);
                (self.evidence.get(terrain) + ratio).max(0.0)
            };
            self.evidence.set(terrain, updated);
        }
        self.phases_since_switch = self.phases_since_switch.saturating_add(1);
        if self.phases_since_switch < self.config.dwell_phases {
            return None;
        }
        let mut best = None;
        for terrain in Terrain::ALL {
            let evidence = self.evidence.get(terrain);
            if evidence >= self.config.evidence_threshold && best.is_none_or(|(_, most)| evidence > most) {
                best = Some((terrain, evidence));
            }
        }
        let (terrain, _) = best?;
        self.current = terrain;
        self.evidence = PerTerrain::default();
        self.phases_since_switch = 0;
        self.switches += 1;
        Some(terrain)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sure(terrain: Terrain) -> Classification {
        Classification {
            probabilities: PerTerrain::from_fn(|t| if t == terrain { 0.999_999 } else { 0.000_000_5 }),
        }
    }

    #[test]
    fn one_confident_error_never_switches_two_do() {
        let mut decider = TerrainDecider::new(DeciderConfig::default()).unwrap();
        for _ in 0..20 {
            assert_eq!(decider.observe(&sure(Terrain::Uphill)), None);
            assert_eq!(decider.observe(&sure(Terrain::Flat)), None);
        }
        assert_eq!(decider.decision(), Terrain::Flat);
        assert_eq!(decider.observe(&sure(Terrain::Uphill)), None);
        assert_eq!(decider.observe(&sure(Terrain::Uphill)), Some(Terrain::Uphill));
        assert_eq!(decider.switches(), 1);
    }

    #[test]
    fn dwell_holds_a_fresh_decision() {
        let config = DeciderConfig {
            dwell_phases: 6,
            ..DeciderConfig::default()
        };
        let mut decider = TerrainDecider::new(config).unwrap();
        decider.observe(&sure(Terrain::Uphill));
        assert_eq!(decider.observe(&sure(Terrain::Uphill)), Some(Terrain::Uphill));
        let mut switched_at = None;
        for phase in 1..=10 {
            if decider.observe(&sure(Terrain::Downhill)).is_some() {
                switched_at = Some(phase);
                break;
            }
        }
        assert_eq!(switched_at, Some(6));
    }

    #[test]
    fn the_default_holds_a_decision_for_a_period() {
        let mut decider = TerrainDecider::new(DeciderConfig::default()).unwrap();
        decider.observe(&sure(Terrain::Uphill));
        assert_eq!(decider.observe(&sure(Terrain::Uphill)), Some(Terrain::Uphill));
        let switched_back = (1..=40).find(|_| decider.observe(&sure(Terrain::Flat)).is_some());
        assert_eq!(switched_back, Some(32));
    }

    #[test]
    fn skips_are_counted_and_keep_the_decision() {
        let mut decider = TerrainDecider::new(DeciderConfig::default()).unwrap();
        decider.observe(&sure(Terrain::Downhill));
        decider.skip();
        assert_eq!(decider.skipped(), 1);
        assert_eq!(decider.decision(), Terrain::Flat);
        assert_eq!(decider.observe(&sure(Terrain::Downhill)), Some(Terrain::Downhill));
    }

    #[test]
    fn a_cap_at_the_threshold_is_refused() {
        let config = DeciderConfig {
            evidence_cap: 8.0,
            ..DeciderConfig::default()
        };
        assert!(
            TerrainDecider::new(config)
                .unwrap_err()
                .to_string()
                .contains("one phase never switches")
        );
    }
}
