//! Setting each fall of a trial beside the random pushes just before it, so a benchmark can say which falls
//! a push caused and whether a better correction could have changed the result.
//!
//! The pushes come from the simulator's ground truth (`GroundTruth::last_push`); their times and directions
//! depend only on the seed, never on the policy, so the same push can be named across methods.

use std::time::Duration;

use serde::Serialize;

use session::lockstep::walk::WalkSummary;
use session::topics::PushRecord;

/// Pushes that started at most this long before a fall are named as its likely cause. A backward push
/// took 1.16 and 1.25 s to bring the torso past the simulator's fall tilt in the two falls traced (learned
/// policy, seeds 7 and 13, `--record-dir`), and a pushed torso was seen to lean for 0.4–1.1 s before it went
/// (docs/experiments/fall-causes.md).
pub const FALL_CAUSE_WINDOW: Duration = Duration::from_millis(1500);

/// One run of a trial.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct TrialRun {
    /// The run's seed.
    pub seed: u64,
    /// Distance before falling or at the time limit, m.
    pub distance_m: f64,
    /// Simulated time of the fall, s; `None` when the run reached the limit.
    pub fall_time_s: Option<f64>,
    /// Random pushes during the run.
    pub pushes: u32,
    /// The pushes that started within [`FALL_CAUSE_WINDOW`] before the fall, oldest first.
    pub pushes_before_fall: Vec<PushRecord>,
    /// When the run's first double push began: the first push followed by another within
    /// [`FALL_CAUSE_WINDOW`]. The schedule depends only on the seed, so every method meets it at the same
    /// time, if it gets that far.
    pub first_double_push_s: Option<f64>,
}

impl TrialRun {
    /// The run as a walk summary describes it.
    pub fn of(summary: &WalkSummary) -> TrialRun {
        let pushes_before_fall = summary
            .fall_time_s
            .map(|fall| pushes_before(&summary.pushes, fall, FALL_CAUSE_WINDOW))
            .unwrap_or_default();
        TrialRun {
            seed: summary.seed,
            distance_m: summary.distance_m.max(0.0),
            fall_time_s: summary.fall_time_s,
            pushes: u32::try_from(summary.pushes.len()).unwrap_or(u32::MAX),
            pushes_before_fall,
            first_double_push_s: first_double_push(&summary.pushes, FALL_CAUSE_WINDOW),
        }
    }
}

/// The pushes that started in the `window` before `fall_s` (and not after it).
pub fn pushes_before(pushes: &[PushRecord], fall_s: f64, window: Duration) -> Vec<PushRecord> {
    let earliest = fall_s - window.as_secs_f64();
    pushes
        .iter()
        .filter(|push| push.start_s >= earliest && push.start_s <= fall_s)
        .copied()
        .collect()
}

/// The start of the first push that another follows within `window`.
pub fn first_double_push(pushes: &[PushRecord], window: Duration) -> Option<f64> {
    pushes
        .windows(2)
        .find(|pair| pair[1].start_s - pair[0].start_s <= window.as_secs_f64())
        .map(|pair| pair[0].start_s)
}

/// How a method's falls relate to the pushes.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub struct FallCauses {
    /// Runs that fell.
    pub falls: u32,
    /// Falls with no push in the window before them.
    pub without_push: u32,
    /// Falls with exactly one push in the window.
    pub after_one_push: u32,
    /// Falls with two or more pushes in the window: a double push, twice the impulse within the window.
    pub after_several_pushes: u32,
    /// Falls that came with the run's first double push among the pushes before them.
    pub at_first_double_push: u32,
    /// The share of all walking time that lies within the window after some push, 0..1: how often a
    /// fall at a random instant would have a push before it by chance.
    pub chance_of_a_push_in_the_window: f64,
}

impl FallCauses {
    /// Count the falls of `runs`, which walked `walked_s` seconds in all, `time_after_pushes_s` of them
    /// within the window after some push (see [`time_after_pushes`]).
    pub fn of(runs: &[TrialRun], walked_s: f64, time_after_pushes_s: f64) -> FallCauses {
        let mut causes = FallCauses::default();
        for run in runs.iter().filter(|run| run.fall_time_s.is_some()) {
            causes.falls += 1;
            match run.pushes_before_fall.len() {
                0 => causes.without_push += 1,
                1 => causes.after_one_push += 1,
                _ => causes.after_several_pushes += 1,
            }
            if let Some(double) = run.first_double_push_s
                && run.pushes_before_fall.iter().any(|push| push.start_s == double)
            {
                causes.at_first_double_push += 1;
            }
        }
        causes.chance_of_a_push_in_the_window = if walked_s > 0.0 {
            (time_after_pushes_s / walked_s).clamp(0.0, 1.0)
        } else {
            0.0
        };
        causes
    }
}

/// How much of a run's `duration_s` lies within `window` after one of its pushes (overlaps counted once).
pub fn time_after_pushes(pushes: &[PushRecord], duration_s: f64, window: Duration) -> f64 {
    let mut covered = 0.0;
    let mut covered_until = f64::NEG_INFINITY;
    for push in pushes {
        let start = push.start_s.max(covered_until);
        let end = (push.start_s + window.as_secs_f64()).min(duration_s);
        if end > start {
            covered += end - start;
        }
        covered_until = covered_until.max(end);
    }
    covered
}

#[cfg(test)]
mod tests {
    use super::*;

    fn push(number: u32, start_s: f64) -> PushRecord {
        PushRecord {
            number,
            start_s,
            direction_deg: 180.0,
            impulse_ns: 1.25,
        }
    }

    #[test]
    fn only_pushes_in_the_window_before_the_fall_are_named() {
        let pushes = [push(1, 2.0), push(2, 13.7), push(3, 13.9), push(4, 20.0)];
        assert_eq!(FALL_CAUSE_WINDOW, Duration::from_millis(1500));
        assert_eq!(first_double_push(&pushes, FALL_CAUSE_WINDOW), Some(13.7));
        assert_eq!(first_double_push(&pushes[..2], FALL_CAUSE_WINDOW), None);
        let named = pushes_before(&pushes, 14.4, FALL_CAUSE_WINDOW);
        assert_eq!(named.iter().map(|p| p.number).collect::<Vec<_>>(), [2, 3]);
        assert!(pushes_before(&pushes, 12.0, FALL_CAUSE_WINDOW).is_empty());
    }

    #[test]
    fn falls_are_counted_by_the_pushes_before_them() {
        let run = |fall: Option<f64>, before: Vec<PushRecord>| TrialRun {
            seed: 1,
            distance_m: 1.0,
            fall_time_s: fall,
            pushes: 4,
            first_double_push_s: before
                .first()
                .filter(|_| before.len() > 1)
                .map(|push| push.start_s),
            pushes_before_fall: before,
        };
        let runs = [
            run(Some(14.4), vec![push(2, 13.7), push(3, 13.9)]),
            run(Some(30.0), vec![push(7, 29.5)]),
            run(Some(40.0), vec![]),
            run(None, vec![]),
        ];
        let causes = FallCauses::of(&runs, 100.0, 25.0);
        assert_eq!(
            (
                causes.falls,
                causes.without_push,
                causes.after_one_push,
                causes.after_several_pushes
            ),
            (3, 1, 1, 1)
        );
        assert_eq!(causes.at_first_double_push, 1);
        assert!((causes.chance_of_a_push_in_the_window - 0.25).abs() < 1e-12);
    }

    #[test]
    fn overlapping_windows_count_once_and_stop_at_the_end_of_the_run() {
        let pushes = [push(1, 1.0), push(2, 1.5), push(3, 9.8)];
        // [1, 3) and [9.8, 10): 2.0 s + 0.2 s.
        let covered = time_after_pushes(&pushes, 10.0, FALL_CAUSE_WINDOW);
        assert!((covered - 2.2).abs() < 1e-9, "{covered}");
    }
}
