//! Estimating the demonstrating operator from their own logs (`station policy learn --operator-model`): the
//! reaction delay and, per joint, the hand's first-order lag, then the aims to learn from.
//!
//! A real operator's reaction time is not known in advance, and a scripted one's should not be read from
//! its configuration: the learner must see only what was recorded. Every candidate delay from 0 to
//! [`LONGEST_REACTION_LAG`] in steps of one body cycle is tried; at each, every demonstrated joint gets a
//! hand fit (`control::policy::fit_hand`), and the delay whose fits leave the smallest residual (the output
//! error of the hand run on the readings alone, which tremor does not bias), relative to each joint's
//! correction variance, wins. A joint whose fit explains less than [`MINIMUM_EXPLAINED`] of its
//! variance (tremor on a handle axis the operator never used) counts as unexplained, 1, at every delay, so
//! it cannot pull the choice towards wherever its noise happens to fit best.

use std::collections::BTreeMap;
use std::time::Duration;

use control::policy::{
    DemonstrationSample, HandFit, HandModel, LaggedStep, SensorPairing, fit_hand, input_value,
};
use protocol::{HipCorrection, HipTerms, PolicyInput};

use super::pairing::{DemonstrationLog, PairedStep, paired_steps};

/// The longest reaction delay tried. Human visual reaction is 200–300 ms; 600 ms leaves room for a slow
/// operator while staying under the 800 ms walk period, whose repeat would alias a longer delay.
pub const LONGEST_REACTION_LAG: Duration = Duration::from_millis(600);

/// A joint's fit must explain at least this share of its correction variance to count as a hand that answers
/// the reading; below it the joint is learned as demonstrated.
pub const MINIMUM_EXPLAINED: f64 = 0.5;

/// What was found out about the operator.
#[derive(Debug, Clone, PartialEq)]
pub struct OperatorEstimate {
    /// The delay between a reading and the correction answering it.
    pub reaction_lag: Duration,
    /// Each joint's hand.
    pub hand: HandModel,
    /// Relative residual (residual over correction variance, summed over fitted joints) at every delay
    /// tried, for the printout.
    pub scores: Vec<(Duration, f64)>,
}

/// Why no operator could be estimated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OperatorError {
    /// No frame interval could be measured.
    #[error("the demonstration logs hold fewer than two consecutive sensor frames: no body cycle to step by")]
    NoFrames,
    /// No joint's corrections could be fitted at any delay.
    #[error(
        "no joint's corrections could be fitted with a hand model at any delay up to {longest_ms} ms \
         (too few consecutive corrected frames, or corrections that never move)"
    )]
    NoFit {
        /// The longest delay tried, ms.
        longest_ms: u128,
    },
}

/// Estimate the operator of `logs`, reading each joint's input through `pairing`.
pub fn estimate_operator(
    logs: &[DemonstrationLog],
    pairing: &SensorPairing,
) -> Result<OperatorEstimate, OperatorError> {
    let step = body_cycle(logs).ok_or(OperatorError::NoFrames)?;
    let mut best: Option<(f64, Duration, HipTerms<HandFit>)> = None;
    let mut scores = Vec::new();
    let mut lag = Duration::ZERO;
    while lag <= LONGEST_REACTION_LAG {
        let steps: Vec<Vec<PairedStep>> = logs
            .iter()
            .map(|log| paired_steps(&log.frames, &log.corrections, lag))
            .collect();
        // Each joint's fit with its relative residual; unexplained joints count 1.
        let fits = joints(pairing).map(|(input, joint)| {
            let lagged = lagged_steps(&steps, input, joint);
            let spread = variance(&lagged);
            fit_hand(&lagged)
                .map(|fit| (fit, fit.residual / spread))
                .filter(|(_, relative)| *relative <= 1.0 - MINIMUM_EXPLAINED)
        });
        if fits.iter().any(Option::is_some) {
            let score: f64 = fits
                .iter()
                .map(|fit| fit.map_or(1.0, |(_, relative)| relative))
                .sum();
            scores.push((lag, score));
            if best.as_ref().is_none_or(|(best_score, _, _)| score < *best_score) {
                let hand = |index: usize| fits[index].map_or(HandFit::NONE, |(fit, _)| fit);
                let hands = HipTerms {
                    left_roll: hand(0),
                    left_pitch: hand(1),
                    right_roll: hand(2),
                    right_pitch: hand(3),
                };
                best = Some((score, lag, hands));
            }
        }
        lag += step;
    }
    let (_, reaction_lag, hands) = best.ok_or(OperatorError::NoFit {
        longest_ms: LONGEST_REACTION_LAG.as_millis(),
    })?;
    Ok(OperatorEstimate {
        reaction_lag,
        hand: HandModel { step, hands },
        scores,
    })
}

/// The operator's aims: each step's correction with the hand's lag taken out, joint by joint. Steps whose
/// previous frame was not corrected cannot be unlagged and are left out.
pub fn aims(steps: &[PairedStep], hand: &HandModel) -> Vec<DemonstrationSample> {
    steps
        .iter()
        .filter_map(|step| {
            let previous = step.previous_correction?;
            let now = step.sample.correction;
            let hands = &hand.hands;
            Some(DemonstrationSample {
                imu: step.sample.imu,
                correction: HipCorrection {
                    left_roll: hands.left_roll.intent(now.left_roll, previous.left_roll),
                    left_pitch: hands.left_pitch.intent(now.left_pitch, previous.left_pitch),
                    right_roll: hands.right_roll.intent(now.right_roll, previous.right_roll),
                    right_pitch: hands.right_pitch.intent(now.right_pitch, previous.right_pitch),
                },
            })
        })
        .collect()
}

/// Which correction field a joint reads.
type JointField = fn(&HipCorrection) -> f32;

fn joints(pairing: &SensorPairing) -> [(PolicyInput, JointField); 4] {
    [
        (pairing.left_roll, |c| c.left_roll),
        (pairing.left_pitch, |c| c.left_pitch),
        (pairing.right_roll, |c| c.right_roll),
        (pairing.right_pitch, |c| c.right_pitch),
    ]
}

/// One joint's steps from every log, in order; a step follows the one before it only within a log and
/// from one frame to the next.
fn lagged_steps(logs: &[Vec<PairedStep>], input: PolicyInput, joint: JointField) -> Vec<LaggedStep> {
    let mut lagged = Vec::new();
    for steps in logs {
        let mut last_sequence: Option<u64> = None;
        for step in steps {
            let (Some(previous), Some(previous_imu)) = (step.previous_correction, step.previous_imu) else {
                continue;
            };
            lagged.push(LaggedStep {
                reading: input_value(input, &step.sample.imu),
                correction: joint(&step.sample.correction),
                previous_correction: joint(&previous),
                previous_reading: input_value(input, &previous_imu),
                follows_previous: last_sequence.is_some_and(|last| last + 1 == step.sequence),
            });
            last_sequence = Some(step.sequence);
        }
    }
    lagged
}

fn variance(steps: &[LaggedStep]) -> f64 {
    let count = steps.len().max(1) as f64;
    let mean = steps.iter().map(|step| f64::from(step.correction)).sum::<f64>() / count;
    steps
        .iter()
        .map(|step| (f64::from(step.correction) - mean).powi(2))
        .sum::<f64>()
        / count
}

/// The median time between consecutive frames over all logs: the body cycle the logs were recorded at.
fn body_cycle(logs: &[DemonstrationLog]) -> Option<Duration> {
    let mut intervals: Vec<u64> = logs
        .iter()
        .flat_map(|log| consecutive_intervals(&log.frames))
        .collect();
    if intervals.is_empty() {
        return None;
    }
    let middle = intervals.len() / 2;
    let (_, median, _) = intervals.select_nth_unstable(middle);
    (*median > 0).then(|| Duration::from_nanos(*median))
}

fn consecutive_intervals(frames: &BTreeMap<u64, protocol::SensorFrame>) -> Vec<u64> {
    frames
        .iter()
        .zip(frames.iter().skip(1))
        .filter(|((first, _), (second, _))| **second == **first + 1)
        .map(|((_, first), (_, second))| second.robot_time_ns.saturating_sub(first.robot_time_ns))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::SensorFrame;

    /// A log of an operator aiming 0.5 rad per rad of torso pitch, `delay_frames` late, through a hand
    /// that keeps `retention` of its last value each 12 ms frame.
    fn operator_log(delay_frames: usize, retention: f32, frames: usize) -> DemonstrationLog {
        trembling_operator_log(delay_frames, retention, frames, 0.0)
    }

    /// [`operator_log`] with Gaussian tremor of `recorded_tremor` rad added to each recorded correction but not
    /// to the hand's state, as the scripted demonstrator trembles.
    fn trembling_operator_log(
        delay_frames: usize,
        retention: f32,
        frames: usize,
        recorded_tremor: f64,
    ) -> DemonstrationLog {
        let mut noise = control::demonstrator::NormalNoise::new(11);
        let pitch = |k: usize| {
            let time = k as f32 * 0.012;
            0.06 * (std::f32::consts::TAU * 2.5 * time).sin() + 0.04 * (0.7 * time).sin()
        };
        let mut log = DemonstrationLog::default();
        let mut correction = 0.0_f32;
        for k in 0..frames {
            let mut frame = SensorFrame {
                sequence: k as u64,
                robot_time_ns: k as u64 * 12_000_000,
                ..SensorFrame::default()
            };
            frame.imu.angles.pitch = pitch(k);
            log.frames.insert(k as u64, frame);
            // The agent smooths with a running mean of 5, so the operator here answers the raw pitch and the
            // fit sees it smoothed: close enough for the delay to be found to within a frame or two.
            let seen = pitch(k.saturating_sub(delay_frames));
            let tremor = 0.0005 * ((k * 7919 % 101) as f32 / 50.0 - 1.0);
            correction = retention * correction + (1.0 - retention) * 0.5 * seen + tremor;
            let recorded = correction + (recorded_tremor * noise.sample()) as f32;
            log.corrections.insert(
                k as u64,
                HipCorrection {
                    left_pitch: recorded,
                    right_pitch: recorded,
                    ..HipCorrection::default()
                },
            );
        }
        log
    }

    #[test]
    fn the_delay_and_the_hand_are_found_from_the_log_alone() {
        let log = operator_log(21, 0.86, 6000);
        let estimate =
            estimate_operator(std::slice::from_ref(&log), &control::policy::angle_pairing()).unwrap();
        assert_eq!(estimate.hand.step, Duration::from_millis(12));
        // 21 frames = 252 ms; the running mean of 5 adds 24 ms of its own delay, which the fit takes out.
        let lag_ms = estimate.reaction_lag.as_millis();
        assert!((216..=264).contains(&lag_ms), "{lag_ms} ms");
        let hands = &estimate.hand.hands;
        assert!((hands.left_pitch.retention - 0.86).abs() < 0.03, "{hands:?}");
        assert_eq!(hands.left_roll, HandFit::NONE, "roll was never demonstrated");
        // The aims answer the pitch with the operator's 0.5, the raw corrections with much less.
        let steps = paired_steps(&log.frames, &log.corrections, estimate.reaction_lag);
        let aimed = aims(&steps, &estimate.hand);
        let slope = |samples: &mut dyn Iterator<Item = (f32, f32)>| {
            let (mut xy, mut xx) = (0.0, 0.0);
            for (x, y) in samples {
                xy += x * y;
                xx += x * x;
            }
            xy / xx
        };
        let raw = slope(
            &mut steps
                .iter()
                .map(|s| (s.sample.imu.angles.pitch, s.sample.correction.left_pitch)),
        );
        let aim = slope(
            &mut aimed
                .iter()
                .map(|s| (s.imu.angles.pitch, s.correction.left_pitch)),
        );
        assert!(raw < 0.4, "raw {raw}");
        assert!((aim - 0.5).abs() < 0.06, "aim {aim}");
    }

    #[test]
    fn tremor_on_the_recorded_corrections_shifts_neither_the_delay_nor_the_hand() {
        // The step-4 demonstrations' proportions: 0.003 rad of tremor on a 0.03 rad answer. Ranked by the
        // one-step residual, which carries the tremor twice, this log gave a longer delay and a shorter
        // hand (the step-4 logs: 276 ms and 25 ms for 250 ms and 80 ms).
        let log = trembling_operator_log(21, 0.86, 20_000, 0.003);
        let estimate =
            estimate_operator(std::slice::from_ref(&log), &control::policy::angle_pairing()).unwrap();
        let lag_ms = estimate.reaction_lag.as_millis();
        assert!((216..=264).contains(&lag_ms), "{lag_ms} ms");
        let pitch = estimate.hand.hands.left_pitch;
        assert!((pitch.retention - 0.86).abs() < 0.03, "{pitch:?}");
    }

    #[test]
    fn logs_without_corrections_or_frames_are_refused_by_reason() {
        assert_eq!(
            estimate_operator(&[], &control::policy::angle_pairing()),
            Err(OperatorError::NoFrames)
        );
        let mut log = operator_log(21, 0.86, 300);
        log.corrections.clear();
        assert!(matches!(
            estimate_operator(&[log], &control::policy::angle_pairing()),
            Err(OperatorError::NoFit { longest_ms: 600 })
        ));
    }
}
