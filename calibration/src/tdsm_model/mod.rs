//! Versioned TDSM model files: feature spec, normalisation, per-slot weights, data hash and metrics.
//!
//! One file holds the TDSM model, the conventional (N = 1) network trained on the same windows, a
//! SHA-256 of those windows so that a model can be traced to its data, and the training and offline test
//! metrics. Loading validates every shape against the feature spec, so a corrupt or mismatched file is
//! refused with the file and the field named instead of failing at the first classification.

use std::path::Path;

use control::tdsm::{Dataset, Evaluation, Split, TdsmModel, TrainingReport};
use control::terrain::DeciderConfig;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::file::{self, FileError, Versioned};

/// Where a model's training windows came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrainingData {
    /// SHA-256 (hex) of the training windows, see [`hash_dataset`].
    pub hash: String,
    /// Training windows.
    pub windows: u64,
    /// The recordings (log file names), in data-set order.
    pub sources: Vec<String>,
    /// How the recordings were split into training and test windows.
    pub split: Split,
}

/// Metrics on the held-out windows at training time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OfflineMetrics {
    /// The TDSM model.
    pub tdsm: Evaluation,
    /// The conventional network.
    pub conventional: Option<Evaluation>,
}

/// A TDSM model file's content.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TdsmModelFile {
    /// The time-delay model the station runs.
    pub model: TdsmModel,
    /// The conventional network (one delay) trained on the same windows, for comparison.
    pub conventional: Option<TdsmModel>,
    /// Provenance of the training windows.
    pub training_data: TrainingData,
    /// How training went for the TDSM model.
    pub training: TrainingReport,
    /// How training went for the conventional network.
    pub conventional_training: Option<TrainingReport>,
    /// Test-split metrics recorded at training time.
    pub offline: Option<OfflineMetrics>,
    /// The decider settings chosen for this model, whose phase confidences they depend on; `None` (and a
    /// file without the field) means `DeciderConfig::default()`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub decider: Option<DeciderConfig>,
}

impl Versioned for TdsmModelFile {
    const KIND: &'static str = "tdsm_model";
    const VERSION: u32 = 1;

    fn validate(&self) -> Result<(), (String, String)> {
        self.model
            .validate()
            .map_err(|error| (format!("model.{}", error.field), error.problem))?;
        if let Some(conventional) = &self.conventional {
            conventional
                .validate()
                .map_err(|error| (format!("conventional.{}", error.field), error.problem))?;
            let (ours, theirs) = (&self.model.spec, &conventional.spec);
            if ours.signals != theirs.signals
                || ours.slot_count != theirs.slot_count
                || ours.gait_period != theirs.gait_period
            {
                return Err((
                    "conventional.spec".into(),
                    "reads other signals, slots or gait period than `model.spec`".into(),
                ));
            }
        }
        if let Some(decider) = &self.decider {
            decider
                .validate()
                .map_err(|error| ("decider".to_owned(), error.to_string()))?;
        }
        let hash = &self.training_data.hash;
        if hash.len() != 64 || !hash.bytes().all(|byte| byte.is_ascii_hexdigit()) {
            return Err((
                "training_data.hash".into(),
                format!("is {hash:?}, expected 64 hex digits"),
            ));
        }
        if self.training.phases.len() != self.model.phases.len() {
            return Err((
                "training.phases".into(),
                format!(
                    "has {} entries for a model of {} phases",
                    self.training.phases.len(),
                    self.model.phases.len()
                ),
            ));
        }
        Ok(())
    }
}

/// Read and validate a model file.
pub fn load(path: &Path) -> Result<TdsmModelFile, FileError> {
    file::load(path)
}

/// Validate and write a model file atomically.
pub fn save(path: &Path, model: &TdsmModelFile) -> Result<(), FileError> {
    file::save(path, model)
}

/// SHA-256 (hex) over the spec and every window's set, period, phase, label and feature bits, in order:
/// the same windows give the same hash on every machine.
pub fn hash_dataset(dataset: &Dataset) -> String {
    let mut hasher = Sha256::new();
    // The spec's JSON is deterministic (struct field order); a failure cannot happen for these types,
    // and an empty spec contribution would still leave the windows hashed.
    hasher.update(serde_json::to_vec(&dataset.spec).unwrap_or_default());
    for window in &dataset.windows {
        hasher.update(window.data_set.to_le_bytes());
        hasher.update(window.period.to_le_bytes());
        hasher.update(window.slot.to_le_bytes());
        hasher.update([window.terrain.index() as u8]);
        for value in &window.features {
            hasher.update(value.to_bits().to_le_bytes());
        }
    }
    hasher
        .finalize()
        .iter()
        .map(|byte| format!("{byte:02x}"))
        .collect()
}

#[cfg(test)]
mod tests;
