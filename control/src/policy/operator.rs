//! The operator's hand, identified from the demonstrations themselves, so a table learns what the operator
//! meant rather than how slowly their hand got there.
//!
//! A person's correction follows their aim through a lag: the hand cannot keep up with the step wobble
//! (2.5 Hz in this simulator), so a table fitted to the raw corrections learns a law that is weaker than the
//! one the operator applies to a slow lean. The classic human-operator model is a reaction delay followed
//! by a first-order lag. Per joint, `c[k] = a·c[k−1] + b·x[k−L] + d` is fitted (an ARX model; `a` is the
//! fraction of the previous correction the hand keeps each step), and the operator's aim is recovered as
//! `(c[k] − a·c[k−1]) / (1 − a)`. The delay `L` is chosen by the caller as the one whose fits leave the
//! smallest residual. Everything here is pure arithmetic on recorded numbers.
//!
//! The fit uses an instrumental variable rather than plain least squares. A hand's tremor sits on every
//! recorded correction, so the regressor `c[k−1]` carries noise of its own, and least squares then shrinks
//! `a` towards 0 (errors in variables: an 80 ms hand with the scripted demonstrator's tremor comes out at
//! 58 ms in this module's test). The reading one step earlier, `x[k−L−1]`, moves with `c[k−1]` but was taken before the tremor
//! that sits on it, so it stands in for `c[k−1]` in the normal equations and the bias goes.
//!
//! The residual that ranks the delays is the output error: the hand is run on the readings alone,
//! `ĉ[k] = a·ĉ[k−1] + b·x[k−L] + d`, and compared with what was recorded. The one-step error
//! `c[k] − a·c[k−1] − …` would carry the tremor twice, `n[k] − a·n[k−1]`, so it grows with `a` and pushes
//! the choice towards a longer delay with a shorter hand; the simulated hand carries it once whatever `a`
//! is. On the step-4 demonstrations the one-step ranking chose 276 ms and a 25 ms hand, the output error
//! 240 ms and 80 ms (the scripted operator: 250 ms, of which the reading's smoothing takes about 24 ms, and
//! 80 ms).

use std::time::Duration;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use protocol::HipTerms;

/// Fewer steps than this, or a correction that hardly moves, and no hand is fitted: the aim is taken to be
/// the correction itself.
pub const MINIMUM_HAND_STEPS: usize = 200;

/// A correction whose variance is below this (rad²) is treated as never demonstrated (σ ≈ 0.3 mrad).
pub const MINIMUM_CORRECTION_VARIANCE: f64 = 1e-7;

/// Retention at or beyond this is refused: a hand that keeps 99 % of its last value is not a lag but a
/// hand that never answered the reading, and dividing by `1 − a` would blow its noise up a hundredfold.
pub const MAXIMUM_RETENTION: f64 = 0.99;

/// One demonstrated step of one joint, as the hand model sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LaggedStep {
    /// The reading the operator answered (taken the reaction delay earlier), in the input's unit.
    pub reading: f32,
    /// The correction at this step, rad.
    pub correction: f32,
    /// The correction at the step before, rad.
    pub previous_correction: f32,
    /// The reading one step before `reading`: the instrument for `previous_correction`.
    pub previous_reading: f32,
    /// Whether this step directly follows the one before it in the slice (same run, next frame), so the
    /// simulated hand carries on; at a run's first step it restarts from `previous_correction`.
    pub follows_previous: bool,
}

/// A fitted first-order hand for one joint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HandFit {
    /// Fraction of the previous correction the hand keeps each step (0 = no lag).
    pub retention: f32,
    /// Mean squared output error: the hand run on the readings alone against the recorded corrections,
    /// rad².
    pub residual: f64,
    /// Steps fitted.
    pub steps: usize,
}

impl HandFit {
    /// A hand without lag: the aim is the correction.
    pub const NONE: HandFit = HandFit {
        retention: 0.0,
        residual: 0.0,
        steps: 0,
    };

    /// The operator's aim at a step, from the correction there and at the step before.
    pub fn intent(&self, correction: f32, previous_correction: f32) -> f32 {
        if self.retention <= 0.0 {
            return correction;
        }
        (correction - self.retention * previous_correction) / (1.0 - self.retention)
    }

    /// The hand's time constant for steps `step` apart; `None` without lag.
    pub fn time_constant(&self, step: Duration) -> Option<Duration> {
        if !(self.retention > 0.0 && self.retention < 1.0) {
            return None;
        }
        let seconds = -step.as_secs_f64() / f64::from(self.retention).ln();
        Duration::try_from_secs_f64(seconds).ok()
    }
}

/// The hand model a learned policy was fitted through, recorded in its learning configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HandModel {
    /// The time between two demonstrated steps (the body cycle).
    pub step: Duration,
    /// Each joint's hand; [`HandFit::NONE`] for a joint the operator never moved.
    pub hands: HipTerms<HandFit>,
}

/// Fit the hand of one joint, or `None` when the steps are too few, the correction never moved, or the fit
/// is not a stable lag.
pub fn fit_hand(steps: &[LaggedStep]) -> Option<HandFit> {
    let usable = steps.iter().filter(|step| is_finite(step));
    let count = usable.clone().count();
    if count < MINIMUM_HAND_STEPS {
        return None;
    }
    let mean = usable.clone().map(|step| f64::from(step.correction)).sum::<f64>() / count as f64;
    let variance = usable
        .clone()
        .map(|step| (f64::from(step.correction) - mean).powi(2))
        .sum::<f64>()
        / count as f64;
    if variance < MINIMUM_CORRECTION_VARIANCE {
        return None;
    }
    // Instrumental-variable normal equations Zᵀ·X·β = Zᵀ·c, with Z = (x[k−1], x[k], 1) standing in for
    // X = (c[k−1], x[k], 1). Zᵀ·X is not symmetric, hence LU rather than Cholesky.
    let mut normal = Matrix3::<f64>::zeros();
    let mut right = Vector3::<f64>::zeros();
    for step in usable.clone() {
        let reading = f64::from(step.reading);
        let regressors = Vector3::new(f64::from(step.previous_correction), reading, 1.0);
        let instruments = Vector3::new(f64::from(step.previous_reading), reading, 1.0);
        normal += instruments * regressors.transpose();
        right += instruments * f64::from(step.correction);
    }
    let solution = normal.lu().solve(&right)?;
    let retention = solution[0];
    if !(retention.is_finite() && (0.0..MAXIMUM_RETENTION).contains(&retention)) {
        return None;
    }
    let residual = output_error(steps, &solution) / count as f64;
    Some(HandFit {
        retention: retention as f32,
        residual,
        steps: count,
    })
}

/// The summed squared error of the fitted hand `(a, b, d)` run on the readings alone. It restarts from the
/// recorded correction at each run's first step and after a step that could not be used.
fn output_error(steps: &[LaggedStep], hand: &Vector3<f64>) -> f64 {
    let mut simulated: Option<f64> = None;
    let mut error = 0.0;
    for step in steps {
        if !is_finite(step) {
            simulated = None;
            continue;
        }
        let before = simulated
            .filter(|_| step.follows_previous)
            .unwrap_or(f64::from(step.previous_correction));
        let predicted = hand[0] * before + hand[1] * f64::from(step.reading) + hand[2];
        error += (f64::from(step.correction) - predicted).powi(2);
        simulated = Some(predicted);
    }
    error
}

fn is_finite(step: &LaggedStep) -> bool {
    step.reading.is_finite()
        && step.previous_reading.is_finite()
        && step.correction.is_finite()
        && step.previous_correction.is_finite()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An operator aiming `gain·x` through a first-order hand with retention `retention`, answering a
    /// wobbling reading, with a little deterministic tremor in the hand.
    fn demonstrate(gain: f32, retention: f32, steps: usize) -> Vec<LaggedStep> {
        let mut correction = 0.0_f32;
        let mut out = Vec::new();
        for k in 0..steps {
            let previous = correction;
            let tremor = 0.001 * ((k * 7919 % 101) as f32 / 50.0 - 1.0);
            correction = retention * previous + (1.0 - retention) * gain * wobble(k) + tremor;
            out.push(LaggedStep {
                reading: wobble(k),
                correction,
                previous_correction: previous,
                previous_reading: wobble(k.saturating_sub(1)),
                follows_previous: k > 0,
            });
        }
        out
    }

    /// A torso pitch: the 2.5 Hz step wobble on a slow lean, sampled every 12 ms.
    fn wobble(k: usize) -> f32 {
        let time = k as f32 * 0.012;
        0.06 * (std::f32::consts::TAU * 2.5 * time).sin() + 0.03 * (0.3 * time).sin()
    }

    /// The scripted demonstrator's kind of hand: the lag runs on a clean state and Gaussian tremor of
    /// `tremor` rad is added to each recorded correction only.
    fn trembling_hand(gain: f32, retention: f32, tremor: f64, steps: usize) -> Vec<LaggedStep> {
        let mut noise = crate::demonstrator::NormalNoise::new(7);
        let mut hand = 0.0_f32;
        let mut recorded = 0.0_f32;
        let mut out = Vec::new();
        for k in 0..steps {
            let previous = recorded;
            hand = retention * hand + (1.0 - retention) * gain * wobble(k);
            recorded = hand + (tremor * noise.sample()) as f32;
            out.push(LaggedStep {
                reading: wobble(k),
                correction: recorded,
                previous_correction: previous,
                previous_reading: wobble(k.saturating_sub(1)),
                follows_previous: k > 0,
            });
        }
        out
    }

    #[test]
    fn the_hand_lag_is_recovered_and_the_aim_has_the_operators_gain() {
        let steps = demonstrate(0.5, 0.86, 5000);
        let fit = fit_hand(&steps).unwrap();
        assert!((fit.retention - 0.86).abs() < 0.02, "{fit:?}");
        let tau = fit.time_constant(Duration::from_millis(12)).unwrap();
        assert!((tau.as_secs_f64() - 0.0795).abs() < 0.015, "{tau:?}");
        // The raw corrections answer the 2.5 Hz wobble with much less than the aim's 0.5 rad/rad; the
        // recovered aim has it back.
        let slope = |values: &dyn Fn(&LaggedStep) -> f32| {
            let (mut xy, mut xx) = (0.0, 0.0);
            for step in &steps[100..] {
                xy += step.reading * values(step);
                xx += step.reading * step.reading;
            }
            xy / xx
        };
        let raw = slope(&|step| step.correction);
        let aim = slope(&|step| fit.intent(step.correction, step.previous_correction));
        assert!(raw < 0.4, "raw slope {raw}");
        assert!((aim - 0.5).abs() < 0.03, "aim slope {aim}");
    }

    #[test]
    fn tremor_on_the_recorded_corrections_does_not_shorten_the_hand() {
        // The step-4 demonstrations' proportions: a 0.03 rad wobble answer, 0.003 rad of tremor, an 80 ms
        // hand at 12 ms frames (retention 0.86). Plain least squares put this hand at 58 ms.
        let steps = trembling_hand(0.5, 0.86, 0.003, 20_000);
        let fit = fit_hand(&steps).unwrap();
        let tau = fit.time_constant(Duration::from_millis(12)).unwrap();
        assert!((tau.as_secs_f64() - 0.0795).abs() < 0.012, "{tau:?} from {fit:?}");
    }

    #[test]
    fn a_joint_never_moved_or_too_few_steps_gets_no_hand() {
        let still: Vec<LaggedStep> = (0..1000_usize)
            .map(|k| LaggedStep {
                reading: k as f32 * 1e-3,
                correction: 0.0,
                previous_correction: 0.0,
                previous_reading: k.saturating_sub(1) as f32 * 1e-3,
                follows_previous: k > 0,
            })
            .collect();
        assert_eq!(fit_hand(&still), None);
        assert_eq!(fit_hand(&demonstrate(0.5, 0.86, 100)), None);
        assert_eq!(HandFit::NONE.intent(0.03, 0.01), 0.03);
        assert_eq!(HandFit::NONE.time_constant(Duration::from_millis(12)), None);
    }

    #[test]
    fn non_finite_steps_are_left_out() {
        let mut steps = demonstrate(0.5, 0.5, 1000);
        steps[10].reading = f32::NAN;
        steps[11].correction = f32::INFINITY;
        let fit = fit_hand(&steps).unwrap();
        assert_eq!(fit.steps, 998);
        assert!((fit.retention - 0.5).abs() < 0.03, "{fit:?}");
    }
}
