//! Correction policy files: hand-tuned linear parameters and learned per-bin tables.
//!
//! Two kinds share the versioned envelope of [`crate::file`]:
//! - `hand_tuned_policy` ([`HandTunedPolicy`]): the paper's baseline, C = A·X + B per hip joint. The shipped
//!   parameters are `calibration/data/policy_hand_tuned.json`, also compiled in as
//!   [`HandTunedPolicy::shipped`].
//! - `learned_policy` ([`LearnedPolicyFile`]): a binned table learned from demonstrations, with the fit
//!   statistics (the Fig. 7 plot) and the learning configuration that produced it.
//!
//! A file of the wrong kind, version or shape is refused with an error that names the file and the field;
//! callers then run without that policy. [`load_policy`] reads either kind and returns the executable
//! [`protocol::CorrectionPolicy`].

mod hand_tuned;
mod learned;

use std::path::Path;

pub use hand_tuned::HandTunedPolicy;
pub use learned::LearnedPolicyFile;
use protocol::CorrectionPolicy;

use crate::file::{self, FileError, Versioned};

/// Read a policy file of either kind and return the policy it holds.
pub fn load_policy(path: &Path) -> Result<CorrectionPolicy, FileError> {
    let bytes = std::fs::read(path).map_err(|source| FileError::Io {
        path: path.to_owned(),
        operation: "read",
        source,
    })?;
    parse_policy(path, &bytes)
}

/// Parse a policy file's bytes of either kind. `path` only names the file in errors.
pub fn parse_policy(path: &Path, bytes: &[u8]) -> Result<CorrectionPolicy, FileError> {
    #[derive(serde::Deserialize)]
    struct KindOnly {
        kind: String,
    }
    let kind = serde_json::from_slice::<KindOnly>(bytes)
        .map(|envelope| envelope.kind)
        .map_err(|error| FileError::Parse {
            path: path.to_owned(),
            message: error.to_string(),
        })?;
    if kind == LearnedPolicyFile::KIND {
        Ok(file::parse::<LearnedPolicyFile>(path, bytes)?.learned.policy)
    } else {
        // Anything else is parsed as hand-tuned, whose kind check names both the found and expected kind.
        Ok(file::parse::<HandTunedPolicy>(path, bytes)?.to_policy())
    }
}

/// A policy check failure as the `(field, problem)` pair [`Versioned::validate`] returns.
fn policy_problem(policy: &CorrectionPolicy, prefix: &str) -> Result<(), (String, String)> {
    control::policy::validate(policy).map_err(|error| (prefix.to_owned(), error.to_string()))
}
