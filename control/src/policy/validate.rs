//! Checking a policy before it is accepted: shape, finiteness, bins and interval.

use protocol::{BinnedTerm, CorrectionPolicy, HipTerms, LinearTerm};

/// The largest table a binned term may carry; the paper's has 256 bins.
pub const MAXIMUM_BINS: usize = 4096;

/// The largest correction or offset a policy may ask for, rad. Well beyond γ = 0.1 so that any sensible
/// policy passes, but small enough that a corrupt table cannot throw the legs around.
pub const MAXIMUM_CORRECTION: f32 = 0.5;

/// Why a policy was refused. The field is a dotted path such as `terms.left_roll.correction[17]`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PolicyError {
    /// The correction interval is 0; Algorithm 1 needs m ≥ 1.
    #[error("policy field `interval` is 0, it must be at least 1")]
    ZeroInterval,
    /// A number is NaN or infinite.
    #[error("policy field `{field}` is {value}, it must be finite")]
    NotFinite {
        /// Dotted path of the field.
        field: String,
        /// The value.
        value: f32,
    },
    /// A table has no bins or too many.
    #[error("policy field `{field}` has {count} bins, it must have 1..={MAXIMUM_BINS}")]
    BinCount {
        /// Dotted path of the field.
        field: String,
        /// The number of bins.
        count: usize,
    },
    /// A table's range is empty or inverted.
    #[error(
        "policy field `{field}` has minimum {minimum} and maximum {maximum}, minimum must be below maximum"
    )]
    EmptyRange {
        /// Dotted path of the term.
        field: String,
        /// Lower edge.
        minimum: f32,
        /// Upper edge.
        maximum: f32,
    },
    /// A correction or offset exceeds [`MAXIMUM_CORRECTION`].
    #[error("policy field `{field}` is {value} rad, beyond the ±{MAXIMUM_CORRECTION} rad limit")]
    TooLarge {
        /// Dotted path of the field.
        field: String,
        /// The value.
        value: f32,
    },
}

/// Check that `policy` can be executed as written.
pub fn validate(policy: &CorrectionPolicy) -> Result<(), PolicyError> {
    match policy {
        CorrectionPolicy::OpenLoop => Ok(()),
        CorrectionPolicy::Linear { terms, interval } => {
            check_interval(*interval)?;
            for_each_term(terms, validate_linear)
        }
        CorrectionPolicy::Binned { terms, interval } => {
            check_interval(*interval)?;
            for_each_term(terms, validate_binned)
        }
        CorrectionPolicy::Stepping {
            terms,
            feet,
            interval,
        } => {
            check_interval(*interval)?;
            for_each_term(terms, validate_linear)?;
            for (axis, pair) in [("forward", &feet.forward), ("left", &feet.left)] {
                for (index, term) in pair.iter().enumerate() {
                    validate_linear(&format!("feet.{axis}[{index}]"), term)?;
                }
            }
            Ok(())
        }
    }
}

fn check_interval(interval: u32) -> Result<(), PolicyError> {
    if interval == 0 {
        Err(PolicyError::ZeroInterval)
    } else {
        Ok(())
    }
}

fn for_each_term<T>(
    terms: &HipTerms<T>,
    check: impl Fn(&str, &T) -> Result<(), PolicyError>,
) -> Result<(), PolicyError> {
    check("terms.left_roll", &terms.left_roll)?;
    check("terms.left_pitch", &terms.left_pitch)?;
    check("terms.right_roll", &terms.right_roll)?;
    check("terms.right_pitch", &terms.right_pitch)
}

fn finite(field: impl FnOnce() -> String, value: f32) -> Result<(), PolicyError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(PolicyError::NotFinite {
            field: field(),
            value,
        })
    }
}

fn bounded(field: impl Fn() -> String, value: f32) -> Result<(), PolicyError> {
    finite(&field, value)?;
    if value.abs() > MAXIMUM_CORRECTION {
        return Err(PolicyError::TooLarge {
            field: field(),
            value,
        });
    }
    Ok(())
}

fn validate_linear(name: &str, term: &LinearTerm) -> Result<(), PolicyError> {
    finite(|| format!("{name}.gain"), term.gain)?;
    bounded(|| format!("{name}.offset"), term.offset)
}

fn validate_binned(name: &str, term: &BinnedTerm) -> Result<(), PolicyError> {
    finite(|| format!("{name}.minimum"), term.minimum)?;
    finite(|| format!("{name}.maximum"), term.maximum)?;
    if term.minimum >= term.maximum {
        return Err(PolicyError::EmptyRange {
            field: name.to_owned(),
            minimum: term.minimum,
            maximum: term.maximum,
        });
    }
    let count = term.correction.len();
    if count == 0 || count > MAXIMUM_BINS {
        return Err(PolicyError::BinCount {
            field: format!("{name}.correction"),
            count,
        });
    }
    for (index, &value) in term.correction.iter().enumerate() {
        bounded(|| format!("{name}.correction[{index}]"), value)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::PolicyInput;

    fn binned(correction: Vec<f32>, interval: u32) -> CorrectionPolicy {
        let term = BinnedTerm {
            input: PolicyInput::AccelerometerX,
            minimum: -19.6,
            maximum: 19.6,
            correction,
        };
        CorrectionPolicy::Binned {
            terms: HipTerms {
                left_roll: term.clone(),
                left_pitch: term.clone(),
                right_roll: term.clone(),
                right_pitch: term,
            },
            interval,
        }
    }

    #[test]
    fn accepts_a_sane_table_and_names_the_bad_field() {
        assert_eq!(validate(&binned(vec![0.0; 256], 1)), Ok(()));
        assert_eq!(validate(&CorrectionPolicy::OpenLoop), Ok(()));
        assert_eq!(
            validate(&binned(vec![0.0; 256], 0)),
            Err(PolicyError::ZeroInterval)
        );
        let mut table = vec![0.0; 256];
        table[17] = f32::NAN;
        let message = validate(&binned(table, 2)).unwrap_err().to_string();
        assert!(message.contains("terms.left_roll.correction[17]"), "{message}");
        let message = validate(&binned(vec![], 2)).unwrap_err().to_string();
        assert!(message.contains("0 bins"), "{message}");
        let message = validate(&binned(vec![0.9; 4], 2)).unwrap_err().to_string();
        assert!(message.contains("0.9 rad"), "{message}");
    }

    #[test]
    fn refuses_inverted_ranges_and_nan_gains() {
        let mut policy = binned(vec![0.0; 8], 1);
        if let CorrectionPolicy::Binned { terms, .. } = &mut policy {
            terms.right_pitch.minimum = 30.0;
        }
        assert!(
            matches!(validate(&policy), Err(PolicyError::EmptyRange { field, .. }) if field == "terms.right_pitch")
        );
        let term = LinearTerm {
            input: PolicyInput::TorsoRoll,
            gain: f32::INFINITY,
            offset: 0.0,
        };
        let linear = CorrectionPolicy::Linear {
            terms: HipTerms {
                left_roll: term,
                left_pitch: term,
                right_roll: term,
                right_pitch: term,
            },
            interval: 1,
        };
        let message = validate(&linear).unwrap_err().to_string();
        assert!(message.contains("terms.left_roll.gain"), "{message}");
    }
}
