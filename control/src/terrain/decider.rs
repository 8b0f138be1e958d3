//! Turns per-phase classifications into a terrain decision that does not flap.
//!
//! Each candidate terrain accumulates evidence against the current decision, a one-sided cumulative sum
//! of log-probability ratios (CUSUM): a phase that favours the candidate adds at most `evidence_cap`, a
//! phase that favours the current terrain takes evidence away, and nothing goes below zero. The decision
//! switches when a candidate's evidence reaches `evidence_threshold` and at least `dwell_phases` phases
//! have passed since the last switch. Because the cap is below the threshold, a single misclassified
//! phase, however confident, can never switch the gait.
//!
//! A push shows in the robot's own gyroscope, and the networks are confidently wrong in the phases it
//! shakes (in the simulator every misclassified phase on flat ground had a peak horizontal angular rate
//! above 0.3 rad/s, against a median of 0.2 for the right ones). So a phase whose peak rate is above
//! `disturbance_rate_limit`, and the `disturbance_hold_phases` after it, add no evidence: the decision
//! waits for calm phases instead of following the shaken ones.

use serde::{Deserialize, Serialize};

use crate::tdsm::{Classification, PerTerrain, Terrain};

/// The default gate: peak √(GyrX² + GyrY²) above which a phase counts as disturbed, rad/s.
pub const DEFAULT_DISTURBANCE_RATE_LIMIT: f64 = 0.5;
/// The default number of phases after a disturbed one that are held too.
pub const DEFAULT_DISTURBANCE_HOLD_PHASES: u32 = 0;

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
    /// A phase whose peak horizontal angular rate (rad/s) is above this adds no evidence; `None` turns
    /// the gate off.
    #[serde(default)]
    pub disturbance_rate_limit: Option<f64>,
    /// Phases after a disturbed one that add no evidence either (the body is still swaying).
    #[serde(default)]
    pub disturbance_hold_phases: u32,
    /// The dwell in seconds of walking: when set, it replaces `dwell_phases` with as many of the model's
    /// slots as cover it ([`DeciderConfig::in_slots`]), so one setting means the same at every timing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dwell_seconds: Option<f64>,
}

impl Default for DeciderConfig {
    /// Two confident phases in a row switch (0.8 s at the paper's timing); one never does. How confident
    /// a model's phases are depends on its training, so a model file may carry its own decider settings
    /// (the shipped one does: threshold 7, see docs/tdsm.md); these defaults are for a model that does
    /// not. (A threshold of 7 or 6 switched falsely in the synthetic transition test, whose networks are
    /// weaker.) The dwell is
    /// one period (32 phases): the agent only changes gait at a period boundary, so a shorter dwell only
    /// lets the decision flap while the feet straddle a slope's edge (8 phases did, in the simulator).
    fn default() -> Self {
        DeciderConfig {
            evidence_threshold: 8.0,
            evidence_cap: 5.0,
            dwell_phases: 32,
            probability_floor: 1e-4,
            initial: Terrain::Flat,
            disturbance_rate_limit: Some(DEFAULT_DISTURBANCE_RATE_LIMIT),
            disturbance_hold_phases: DEFAULT_DISTURBANCE_HOLD_PHASES,
            dwell_seconds: None,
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
    /// The dwell in seconds is negative or not finite.
    #[error("decider `dwell_seconds` is {seconds}, expected a finite number of seconds ≥ 0 (or none)")]
    DwellSeconds {
        /// The value given.
        seconds: f64,
    },
    /// The disturbance limit is not a positive finite rate.
    #[error("decider `disturbance_rate_limit` is {limit}, expected a finite rate > 0 rad/s (or none)")]
    DisturbanceLimit {
        /// The limit.
        limit: f64,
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
        if let Some(limit) = self.disturbance_rate_limit
            && !(limit.is_finite() && limit > 0.0)
        {
            return Err(DeciderConfigError::DisturbanceLimit { limit });
        }
        if let Some(seconds) = self.dwell_seconds
            && !(seconds.is_finite() && seconds >= 0.0)
        {
            return Err(DeciderConfigError::DwellSeconds { seconds });
        }
        Ok(())
    }

    /// The same settings with `dwell_seconds`, when given, turned into whole slots of `slot_duration`
    /// (rounded up, so the dwell is never shorter than asked). Without a slot duration (a model that does
    /// not know its gait period) `dwell_phases` stands.
    pub fn in_slots(&self, slot_duration: Option<std::time::Duration>) -> DeciderConfig {
        let (Some(seconds), Some(slot)) = (self.dwell_seconds, slot_duration) else {
            return *self;
        };
        let slot_seconds = slot.as_secs_f64();
        if !(slot_seconds > 0.0 && seconds.is_finite() && seconds >= 0.0) {
            return *self;
        }
        // A float-to-int cast saturates; a dwell beyond u32::MAX slots means "never switch again".
        let slots = (seconds / slot_seconds - 1e-9).ceil().max(0.0) as u32;
        DeciderConfig {
            dwell_phases: slots,
            ..*self
        }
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
    disturbed: u64,
    /// Phases still to hold after the last disturbed one.
    hold_remaining: u32,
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
            disturbed: 0,
            hold_remaining: 0,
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

    /// Phases whose classification added no evidence because the phase, or one shortly before it, was
    /// disturbed.
    pub fn disturbed(&self) -> u64 {
        self.disturbed
    }

    /// Take one phase's classification and the peak horizontal angular rate of its frames (rad/s): a
    /// disturbed phase, or one of the `disturbance_hold_phases` after it, only counts towards the dwell.
    /// Returns the new terrain if the decision switched.
    pub fn observe_gated(
        &mut self,
        classification: &Classification,
        peak_angular_rate: f64,
    ) -> Option<Terrain> {
        let disturbed = self
            .config
            .disturbance_rate_limit
            // A NaN rate is no evidence of calm: it counts as disturbed.
            .is_some_and(|limit| peak_angular_rate.is_nan() || peak_angular_rate > limit);
        if disturbed {
            self.hold_remaining = self.config.disturbance_hold_phases;
        } else if self.hold_remaining > 0 {
            self.hold_remaining -= 1;
        } else {
            return self.observe(classification);
        }
        self.disturbed += 1;
        self.phases_since_switch = self.phases_since_switch.saturating_add(1);
        None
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
    fn a_dwell_in_seconds_becomes_whole_slots_rounded_up() {
        let config = DeciderConfig {
            dwell_seconds: Some(0.8),
            ..DeciderConfig::default()
        };
        // 50 ms slots: 16; 0.4 s slots: 2; 0.3 s slots: 3 (never shorter than asked).
        assert_eq!(
            config
                .in_slots(Some(std::time::Duration::from_millis(50)))
                .dwell_phases,
            16
        );
        assert_eq!(
            config
                .in_slots(Some(std::time::Duration::from_millis(400)))
                .dwell_phases,
            2
        );
        assert_eq!(
            config
                .in_slots(Some(std::time::Duration::from_millis(300)))
                .dwell_phases,
            3
        );
        // No slot duration (a model without its gait period): the dwell in slots stands.
        assert_eq!(config.in_slots(None).dwell_phases, config.dwell_phases);
        let bad = DeciderConfig {
            dwell_seconds: Some(-1.0),
            ..DeciderConfig::default()
        };
        assert!(bad.validate().unwrap_err().to_string().contains("dwell_seconds"));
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
    #[test]
    fn disturbed_phases_and_the_hold_after_them_add_no_evidence() {
        let mut decider = TerrainDecider::new(DeciderConfig::default()).unwrap();
        let limit = DEFAULT_DISTURBANCE_RATE_LIMIT;
        // Two confident errors while shaken (and a NaN rate, which counts as shaken) never switch.
        for _ in 0..10 {
            assert_eq!(decider.observe_gated(&sure(Terrain::Downhill), 2.0 * limit), None);
            assert_eq!(decider.observe_gated(&sure(Terrain::Downhill), f64::NAN), None);
        }
        assert_eq!(decider.disturbed(), 20);
        assert_eq!(decider.evidence().get(Terrain::Downhill), 0.0);
        // Calm phases count again at once (no hold by default).
        assert_eq!(decider.observe_gated(&sure(Terrain::Downhill), 0.5 * limit), None);
        assert_eq!(
            decider.observe_gated(&sure(Terrain::Downhill), 0.5 * limit),
            Some(Terrain::Downhill)
        );
    }

    #[test]
    fn without_a_limit_every_phase_counts() {
        let config = DeciderConfig {
            disturbance_rate_limit: None,
            ..DeciderConfig::default()
        };
        let mut decider = TerrainDecider::new(config).unwrap();
        assert_eq!(decider.observe_gated(&sure(Terrain::Uphill), 10.0), None);
        assert_eq!(
            decider.observe_gated(&sure(Terrain::Uphill), 10.0),
            Some(Terrain::Uphill)
        );
        assert_eq!(decider.disturbed(), 0);
        let bad = DeciderConfig {
            disturbance_rate_limit: Some(-1.0),
            ..DeciderConfig::default()
        };
        assert!(
            TerrainDecider::new(bad)
                .unwrap_err()
                .to_string()
                .contains("disturbance_rate_limit")
        );
    }
    #[test]
    fn a_hold_keeps_the_phases_after_a_disturbed_one_out_too() {
        let config = DeciderConfig {
            disturbance_hold_phases: 2,
            ..DeciderConfig::default()
        };
        let mut decider = TerrainDecider::new(config).unwrap();
        let limit = DEFAULT_DISTURBANCE_RATE_LIMIT;
        assert_eq!(decider.observe_gated(&sure(Terrain::Uphill), 2.0 * limit), None);
        for _ in 0..2 {
            assert_eq!(decider.observe_gated(&sure(Terrain::Uphill), 0.1 * limit), None);
        }
        assert_eq!(decider.disturbed(), 3);
        assert_eq!(decider.observe_gated(&sure(Terrain::Uphill), 0.1 * limit), None);
        assert_eq!(
            decider.observe_gated(&sure(Terrain::Uphill), 0.1 * limit),
            Some(Terrain::Uphill)
        );
    }
}
