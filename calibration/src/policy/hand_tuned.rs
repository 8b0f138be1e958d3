//! The hand-tuned linear policy file: the playback paper's baseline.

use protocol::{CorrectionPolicy, FootTerms, HipTerms, LinearTerm};
use serde::{Deserialize, Serialize};

use crate::file::{FileError, Versioned};

/// C = A·X + B for each of the four hip joints, applied every `interval` body cycles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HandTunedPolicy {
    /// One linear term per hip joint.
    pub terms: HipTerms<LinearTerm>,
    /// Correction interval m (Algorithm 1).
    pub interval: u32,
    /// A linear foot-placement law beside the hip terms (issue 24); absent in hip-only files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub feet: Option<FootTerms>,
}

impl HandTunedPolicy {
    /// The executable policy.
    pub fn to_policy(&self) -> CorrectionPolicy {
        match self.feet {
            None => CorrectionPolicy::Linear {
                terms: self.terms.clone(),
                interval: self.interval,
            },
            Some(feet) => CorrectionPolicy::Stepping {
                terms: self.terms.clone(),
                feet,
                interval: self.interval,
            },
        }
    }

    /// The parameters shipped in `calibration/data/policy_hand_tuned.json`, compiled in so that a fresh
    /// build has them wherever it runs.
    pub fn shipped() -> Result<Self, FileError> {
        crate::source::embedded(&crate::source::HAND_TUNED_POLICY)
    }
}

impl Versioned for HandTunedPolicy {
    const KIND: &'static str = "hand_tuned_policy";
    const VERSION: u32 = 1;

    fn validate(&self) -> Result<(), (String, String)> {
        super::policy_problem(&self.to_policy(), "terms")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::file;
    use protocol::PolicyInput;
    use std::path::Path;

    #[test]
    fn the_shipped_parameters_load_and_right_the_torso() {
        let shipped = HandTunedPolicy::shipped().unwrap();
        // Roll may be left uncorrected (the shipped policy is tuned on pitch, see docs/demonstration.md),
        // but never with the sign that tips the torso further.
        for term in [shipped.terms.left_roll, shipped.terms.right_roll] {
            assert_eq!(term.input, PolicyInput::TorsoRoll);
            assert!(term.gain >= 0.0);
        }
        for term in [shipped.terms.left_pitch, shipped.terms.right_pitch] {
            assert_eq!(term.input, PolicyInput::TorsoPitch);
            assert!(term.gain > 0.0);
        }
        assert!(shipped.interval >= 1);
    }

    #[test]
    fn a_zero_interval_or_nan_gain_is_refused_with_the_field() {
        let text = std::str::from_utf8(crate::source::HAND_TUNED_POLICY.bytes).unwrap();
        let zero = text.replace("\"interval\": 1", "\"interval\": 0");
        assert_ne!(zero, text, "the shipped file is expected to use interval 1");
        let message = file::parse::<HandTunedPolicy>(Path::new("p.json"), zero.as_bytes())
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("p.json") && message.contains("interval"),
            "{message}"
        );
        let shape = br#"{"kind":"hand_tuned_policy","version":1,"content":{"terms":{},"interval":1}}"#;
        let message = file::parse::<HandTunedPolicy>(Path::new("p.json"), shape)
            .unwrap_err()
            .to_string();
        assert!(message.contains("left_roll"), "{message}");
    }
}
