//! The operator's hand, identified from the demonstrations themselves, so a table learns what the operator
//! meant rather than how slowly their hand got there.
//!
//! A person's correction follows their aim through a lag: the hand cannot keep up with the step wobble
//! (2.5 Hz in this simulator), so a table fitted to the raw corrections learns a law that is weaker than the
//! one the operator applies to a slow lean. The classic human-operator model is a reaction delay followed
//! by a first-order lag. Per joint, `c[k] = a·c[k−1] + b·x[k−L] + d` is fitted by least squares (an ARX
//! model; `a` is the fraction of the previous correction the hand keeps each step), and the operator's aim
//! is recovered as `(c[k] − a·c[k−1]) / (1 − a)`. The delay `L` is chosen by the caller as the one whose
//! fits leave the smallest residual. Everything here is pure arithmetic on recorded numbers.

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
}

/// A fitted first-order hand for one joint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HandFit {
    /// Fraction of the previous correction the hand keeps each step (0 = no lag).
    pub retention: f32,
    /// Mean squared residual of the fit, rad².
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
    let mut normal = Matrix3::<f64>::zeros();
    let mut right = Vector3::<f64>::zeros();
    for step in usable.clone() {
        let row = Vector3::new(f64::from(step.previous_correction), f64::from(step.reading), 1.0);
        normal += row * row.transpose();
        right += row * f64::from(step.correction);
    }
    let solution = normal.cholesky()?.solve(&right);
    let retention = solution[0];
    if !(retention.is_finite() && (0.0..MAXIMUM_RETENTION).contains(&retention)) {
        return None;
    }
    let residual = usable
        .map(|step| {
            let predicted = solution[0] * f64::from(step.previous_correction)
                + solution[1] * f64::from(step.reading)
                + solution[2];
            (f64::from(step.correction) - predicted).powi(2)
        })
        .sum::<f64>()
        / count as f64;
    Some(HandFit {
        retention: retention as f32,
        residual,
        steps: count,
    })
}

fn is_finite(step: &LaggedStep) -> bool {
    step.reading.is_finite() && step.correction.is_finite() && step.previous_correction.is_finite()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An operator aiming `gain·x` through a first-order hand with retention `retention`, answering a
    /// wobbling reading, with a little deterministic tremor.
    fn demonstrate(gain: f32, retention: f32, steps: usize) -> Vec<LaggedStep> {
        let mut correction = 0.0_f32;
        let mut out = Vec::new();
        for k in 0..steps {
            let time = k as f32 * 0.012;
            let reading = 0.06 * (std::f32::consts::TAU * 2.5 * time).sin() + 0.03 * (0.3 * time).sin();
            let previous = correction;
            let tremor = 0.001 * ((k * 7919 % 101) as f32 / 50.0 - 1.0);
            correction = retention * previous + (1.0 - retention) * gain * reading + tremor;
            out.push(LaggedStep {
                reading,
                correction,
                previous_correction: previous,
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
    fn a_joint_never_moved_or_too_few_steps_gets_no_hand() {
        let still: Vec<LaggedStep> = (0..1000)
            .map(|k| LaggedStep {
                reading: k as f32 * 1e-3,
                correction: 0.0,
                previous_correction: 0.0,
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
