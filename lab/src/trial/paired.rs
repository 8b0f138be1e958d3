//! Seed-by-seed comparison of two methods run on the same seeds by `station trial --compare`.
//!
//! Distances before a fall are long-tailed, and a set of 20 seeds moves a method's median by tens of
//! metres (docs/demonstration.md). But `--compare` runs every method on the same seeds, so the same push
//! sequence meets each policy, and the difference seed by seed is far less noisy than two medians. This
//! module gives that paired view without assuming a distribution: how many seeds each method won, the
//! median of the differences with a confidence interval from order statistics, and an exact two-sided
//! sign test.

use serde::Serialize;

/// Two distances closer than this, metres, count as a tie. Walks that meet the same fatal push fall
/// within a few centimetres of each other.
pub const TIE_TOLERANCE_M: f64 = 0.1;

/// The confidence asked of the interval on the median difference; the one given is the smallest
/// achievable at or above it with the number of seeds, and is reported.
pub const INTERVAL_CONFIDENCE: f64 = 0.95;

/// How one method fared against another on the same seeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PairedComparison {
    /// The other method, as given.
    pub against: String,
    /// Seeds on which this method walked farther, by more than [`TIE_TOLERANCE_M`].
    pub farther: u32,
    /// Seeds on which it walked less far, by more than [`TIE_TOLERANCE_M`].
    pub shorter: u32,
    /// Seeds within [`TIE_TOLERANCE_M`].
    pub ties: u32,
    /// Median over the seeds of (this method's distance − the other's), metres.
    pub median_difference_m: f64,
    /// A distribution-free confidence interval on that median, metres (order statistics of the
    /// differences); `None` with too few seeds for [`INTERVAL_CONFIDENCE`].
    pub median_difference_interval_m: Option<[f64; 2]>,
    /// The interval's exact confidence.
    pub interval_confidence: Option<f64>,
    /// Exact two-sided sign test on farther against shorter (ties left out): the chance of a split at
    /// least this uneven if neither method were better.
    pub sign_test_p: f64,
}

/// Compare `this` with `other`, seed by seed; both must hold one distance per seed, in the same order.
pub fn compare(against: &str, this: &[f64], other: &[f64]) -> Option<PairedComparison> {
    if this.is_empty() || this.len() != other.len() {
        return None;
    }
    let mut differences: Vec<f64> = this.iter().zip(other).map(|(a, b)| a - b).collect();
    if differences.iter().any(|difference| !difference.is_finite()) {
        return None;
    }
    differences.sort_by(f64::total_cmp);
    let count = |keep: fn(f64) -> bool| differences.iter().filter(|&&d| keep(d)).count() as u32;
    let farther = count(|d| d > TIE_TOLERANCE_M);
    let shorter = count(|d| d < -TIE_TOLERANCE_M);
    let ties = differences.len() as u32 - farther - shorter;
    let interval = median_interval(&differences, INTERVAL_CONFIDENCE);
    Some(PairedComparison {
        against: against.to_owned(),
        farther,
        shorter,
        ties,
        median_difference_m: super::median(&differences),
        median_difference_interval_m: interval.map(|(low, high, _)| [low, high]),
        interval_confidence: interval.map(|(_, _, confidence)| confidence),
        sign_test_p: sign_test(farther, shorter),
    })
}

/// P(X ≤ k) for X ~ Binomial(n, ½), summed in log space so that large n neither overflows nor
/// underflows.
fn binomial_half_cdf(n: u32, k: u32) -> f64 {
    let ln_half = -std::f64::consts::LN_2 * f64::from(n);
    let mut ln_pmf = ln_half;
    let mut total = 0.0;
    for i in 0..=k.min(n) {
        total += ln_pmf.exp();
        ln_pmf += (f64::from(n - i) / f64::from(i + 1)).ln();
    }
    total.min(1.0)
}

/// The interval [d(j), d(n+1−j)] (1-based order statistics) with the largest j whose confidence
/// 1 − 2·P(X ≤ j−1) is at least `wanted`, and that confidence.
fn median_interval(sorted: &[f64], wanted: f64) -> Option<(f64, f64, f64)> {
    let n = u32::try_from(sorted.len()).ok()?;
    let mut best = None;
    for j in 1..=n.div_ceil(2) {
        let confidence = 1.0 - 2.0 * binomial_half_cdf(n, j - 1);
        if confidence < wanted {
            break;
        }
        best = Some((j, confidence));
    }
    let (j, confidence) = best?;
    let low = sorted[j as usize - 1];
    let high = sorted[(n + 1 - j) as usize - 1];
    Some((low, high, confidence))
}

fn sign_test(farther: u32, shorter: u32) -> f64 {
    let decided = farther + shorter;
    if decided == 0 {
        return 1.0;
    }
    (2.0 * binomial_half_cdf(decided, farther.min(shorter))).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn the_binomial_tail_matches_exact_values() {
        // P(X ≤ 5) for n = 20 is 21700/1048576.
        assert!((binomial_half_cdf(20, 5) - 21_700.0 / 1_048_576.0).abs() < 1e-12);
        assert!((binomial_half_cdf(20, 20) - 1.0).abs() < 1e-12);
        assert!((binomial_half_cdf(1, 0) - 0.5).abs() < 1e-15);
        // Large n stays finite.
        assert!((binomial_half_cdf(2000, 1000) - 0.5).abs() < 0.01);
    }

    #[test]
    fn twenty_seeds_give_the_textbook_interval() {
        let differences: Vec<f64> = (1..=20).map(f64::from).collect();
        let zeros = vec![0.0; 20];
        let comparison = compare("other", &differences, &zeros).unwrap();
        // For n = 20 the 95 % interval is [d(6), d(15)] with confidence 1 − 2·0.0207 = 0.9586.
        assert_eq!(comparison.median_difference_interval_m, Some([6.0, 15.0]));
        let confidence = comparison.interval_confidence.unwrap();
        assert!((confidence - 0.958_610_5).abs() < 1e-6, "{confidence}");
        assert_eq!(comparison.median_difference_m, 10.5);
        assert_eq!(
            (comparison.farther, comparison.shorter, comparison.ties),
            (20, 0, 0)
        );
        // 20 of 20 one way: p = 2 / 2^20.
        assert!((comparison.sign_test_p - 2.0 / 1_048_576.0).abs() < 1e-15);
    }

    #[test]
    fn ties_are_left_out_of_the_sign_test_and_few_seeds_give_no_interval() {
        let this = [5.0, 5.05, 1.0, 9.0];
        let other = [5.0, 5.0, 2.0, 3.0];
        let comparison = compare("other", &this, &other).unwrap();
        assert_eq!(
            (comparison.farther, comparison.shorter, comparison.ties),
            (1, 1, 2)
        );
        assert_eq!(comparison.sign_test_p, 1.0);
        // With 4 seeds the best interval, [d(1), d(4)], is only 87.5 % sure.
        assert_eq!(comparison.median_difference_interval_m, None);
        assert_eq!(comparison.interval_confidence, None);
    }

    #[test]
    fn mismatched_or_non_finite_runs_are_not_compared() {
        assert!(compare("other", &[1.0, 2.0], &[1.0]).is_none());
        assert!(compare("other", &[], &[]).is_none());
        assert!(compare("other", &[f64::NAN], &[1.0]).is_none());
    }

    proptest! {
        #[test]
        fn the_interval_holds_the_median_and_swapping_negates(
            pairs in prop::collection::vec((0.0f64..100.0, 0.0f64..100.0), 6..60)
        ) {
            let (a, b): (Vec<f64>, Vec<f64>) = pairs.into_iter().unzip();
            let forward = compare("b", &a, &b).unwrap();
            let backward = compare("a", &b, &a).unwrap();
            let [low, high] = forward.median_difference_interval_m.unwrap();
            prop_assert!(low <= forward.median_difference_m && forward.median_difference_m <= high);
            prop_assert!(forward.interval_confidence.unwrap() >= INTERVAL_CONFIDENCE);
            prop_assert!((forward.median_difference_m + backward.median_difference_m).abs() < 1e-9);
            prop_assert_eq!(forward.farther, backward.shorter);
            prop_assert!((forward.sign_test_p - backward.sign_test_p).abs() < 1e-12);
            prop_assert!(forward.sign_test_p > 0.0 && forward.sign_test_p <= 1.0);
        }
    }
}
