//! Offline evaluation in the paper's terms: the confusion matrix (rows actual, columns estimates), the
//! recognition rate per class and their average (Tables 3–6), and the rate per phase (Fig. 10).
//!
//! The paper's printed tables sum to 1600 down each *column*, so its header has actual and estimate
//! swapped; here rows are always the actual class and a class's rate is its diagonal over its row.

use serde::{Deserialize, Serialize};

use super::dataset::Dataset;
use super::model::{ClassifyError, TdsmModel};
use super::terrain_class::{PerTerrain, Terrain};

/// Counts of (actual, estimated) pairs: `counts.get(actual).get(estimate)`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConfusionMatrix {
    /// One row per actual class, one column per estimate.
    pub counts: PerTerrain<PerTerrain<u64>>,
}

impl ConfusionMatrix {
    /// Count one classification.
    pub fn record(&mut self, actual: Terrain, estimate: Terrain) {
        let mut row = self.counts.get(actual);
        row.set(estimate, row.get(estimate) + 1);
        self.counts.set(actual, row);
    }

    /// Windows whose actual class is `actual`.
    pub fn row_total(&self, actual: Terrain) -> u64 {
        let row = self.counts.get(actual);
        Terrain::ALL.iter().map(|estimate| row.get(*estimate)).sum()
    }

    /// Fraction of `actual` windows recognised as `actual`; `None` when there were none.
    pub fn rate(&self, actual: Terrain) -> Option<f64> {
        let total = self.row_total(actual);
        (total > 0).then(|| self.counts.get(actual).get(actual) as f64 / total as f64)
    }

    /// Mean of the per-class rates over the classes present (the paper's "Average").
    pub fn average_rate(&self) -> f64 {
        let rates: Vec<f64> = Terrain::ALL
            .iter()
            .filter_map(|terrain| self.rate(*terrain))
            .collect();
        if rates.is_empty() {
            0.0
        } else {
            rates.iter().sum::<f64>() / rates.len() as f64
        }
    }
}

/// Recognition rate of one phase over every class.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhaseRate {
    /// The phase.
    pub phase: u16,
    /// Windows classified correctly.
    pub correct: u64,
    /// Windows of this phase.
    pub total: u64,
    /// `correct / total`, 0 when there were none.
    pub rate: f64,
}

/// The results of classifying a dataset.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Evaluation {
    /// Average of the per-class rates, 0..1 (the paper's "Average").
    pub accuracy: f64,
    /// Rate per actual class, 0..1 (0 for an absent class; see `confusion` for counts).
    pub per_class: PerTerrain<f64>,
    /// Rows actual, columns estimates.
    pub confusion: ConfusionMatrix,
    /// Rate per phase (Fig. 10).
    pub per_phase: Vec<PhaseRate>,
    /// Windows classified.
    pub samples: u64,
}

/// Classify every window of `dataset` with `model` and tabulate.
pub fn evaluate(model: &TdsmModel, dataset: &Dataset) -> Result<Evaluation, ClassifyError> {
    let mut confusion = ConfusionMatrix::default();
    let mut per_phase: Vec<PhaseRate> = (0..model.spec.slot_count)
        .map(|phase| PhaseRate {
            phase,
            correct: 0,
            total: 0,
            rate: 0.0,
        })
        .collect();
    for window in &dataset.windows {
        let estimate = model.classify(window.slot, &window.features)?.terrain();
        confusion.record(window.terrain, estimate);
        if let Some(entry) = per_phase.get_mut(usize::from(window.slot)) {
            entry.total += 1;
            entry.correct += u64::from(estimate == window.terrain);
        }
    }
    for entry in &mut per_phase {
        entry.rate = if entry.total > 0 {
            entry.correct as f64 / entry.total as f64
        } else {
            0.0
        };
    }
    Ok(Evaluation {
        accuracy: confusion.average_rate(),
        per_class: PerTerrain::from_fn(|terrain| confusion.rate(terrain).unwrap_or(0.0)),
        confusion,
        per_phase,
        samples: dataset.windows.len() as u64,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_papers_table_four_gives_its_average() {
        // Table 4 with its columns read as the actual class (they sum to 1600 each).
        let mut confusion = ConfusionMatrix::default();
        let columns = [
            (Terrain::Uphill, [1479, 121, 0]),
            (Terrain::Flat, [113, 1451, 36]),
            (Terrain::Downhill, [0, 33, 1567]),
        ];
        for (actual, counts) in columns {
            for (estimate, count) in Terrain::ALL.iter().zip(counts) {
                for _ in 0..count {
                    confusion.record(actual, *estimate);
                }
            }
        }
        assert_eq!(confusion.row_total(Terrain::Flat), 1600);
        assert!((confusion.rate(Terrain::Uphill).unwrap() - 0.924_375).abs() < 1e-9);
        assert!(
            (confusion.average_rate() - 0.9369).abs() < 1e-4,
            "{}",
            confusion.average_rate()
        );
    }

    #[test]
    fn absent_classes_do_not_drag_the_average() {
        let mut confusion = ConfusionMatrix::default();
        confusion.record(Terrain::Flat, Terrain::Flat);
        confusion.record(Terrain::Flat, Terrain::Uphill);
        assert_eq!(confusion.rate(Terrain::Uphill), None);
        assert_eq!(confusion.average_rate(), 0.5);
    }
}
