//! The learned policy file: the per-bin table, its fit statistics and how it was learned.

use control::policy::{LearnedPolicy, LearningConfig};
use protocol::CorrectionPolicy;
use serde::{Deserialize, Serialize};

use crate::file::Versioned;

/// A policy learned from demonstrations.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LearnedPolicyFile {
    /// Where the demonstrations came from (log directory, session names), for the operator.
    pub source: String,
    /// The configuration the table was learned with.
    pub config: LearningConfig,
    /// The table and its fit.
    pub learned: LearnedPolicy,
}

impl Versioned for LearnedPolicyFile {
    const KIND: &'static str = "learned_policy";
    const VERSION: u32 = 1;

    fn validate(&self) -> Result<(), (String, String)> {
        if !matches!(self.learned.policy, CorrectionPolicy::Binned { .. }) {
            return Err((
                "learned.policy".into(),
                "is not a `Binned` table; a learned policy file holds only binned policies".into(),
            ));
        }
        super::policy_problem(&self.learned.policy, "learned.policy")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::file;
    use crate::policy::parse_policy;
    use control::policy::{DemonstrationSample, learn};
    use protocol::{HipCorrection, Imu, Vector3};
    use std::path::Path;

    fn learned_file() -> LearnedPolicyFile {
        let samples: Vec<DemonstrationSample> = (0..2000)
            .map(|index| {
                let x = (index % 200) as f32 * 0.02 - 2.0;
                DemonstrationSample {
                    imu: Imu {
                        accelerometer: Vector3::new(x, -x, -9.8),
                        ..Imu::default()
                    },
                    correction: HipCorrection {
                        left_roll: -0.01 * x,
                        ..HipCorrection::default()
                    },
                }
            })
            .collect();
        let config = LearningConfig::default();
        LearnedPolicyFile {
            source: "synthetic".into(),
            learned: learn(&samples, &config).unwrap(),
            config,
        }
    }

    #[test]
    fn round_trips_and_loads_as_a_policy() {
        let learned = learned_file();
        let bytes = file::to_bytes(&learned).unwrap();
        let back: LearnedPolicyFile = file::parse(Path::new("learned.json"), &bytes).unwrap();
        assert_eq!(back, learned);
        assert_eq!(
            parse_policy(Path::new("learned.json"), &bytes).unwrap(),
            learned.learned.policy
        );
    }

    #[test]
    fn a_table_of_the_wrong_shape_is_refused() {
        let mut learned = learned_file();
        if let CorrectionPolicy::Binned { terms, .. } = &mut learned.learned.policy {
            terms.right_pitch.correction.clear();
        }
        let bytes = file::to_bytes(&learned).unwrap();
        let message = parse_policy(Path::new("learned.json"), &bytes)
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("learned.json") && message.contains("right_pitch"),
            "{message}"
        );
        learned.learned.policy = CorrectionPolicy::OpenLoop;
        let bytes = file::to_bytes(&learned).unwrap();
        let message = parse_policy(Path::new("learned.json"), &bytes)
            .unwrap_err()
            .to_string();
        assert!(message.contains("Binned"), "{message}");
    }
}
