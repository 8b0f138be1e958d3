//! The walk's balance stabiliser: gyroscope (and optionally torso-angle) feedback on the legs' ankles and
//! hips, run by the robot core every body cycle while a walk program runs.
//!
//! The open-loop gait cannot react to a push. This adds the feedback that SPL walks describe publicly: the
//! low-pass filtered gyroscope rate times a gain is added to the support leg's ankle pitch and roll (the
//! ankle strategy: the foot presses its toes or heel, its inner or outer edge, against the tilt), and
//! optionally to the hip joints (the hip strategy). A torso-angle term reacts to the part of the tilt that
//! the slow mean of the tilt does not explain, so it does not fight a slope's steady lean. A separate,
//! slow lean term can bring the torso's mean pitch back to the gait's lean on a slope. It reads only the
//! robot's own IMU; every output is clamped, and a reading that is not finite is skipped.
//!
//! Signs (NAO and LoLA conventions): the gyroscope's y rate is positive when the torso pitches forward, and
//! a positive ankle pitch presses the toes down, which pushes the body back; its x rate is positive when
//! the torso rolls towards its right side, and a positive ankle roll tilts the shank over a flat foot
//! towards its left. So positive gains oppose the motion they measure.

use protocol::{Imu, LegJoints, Side, WalkPhase};
use serde::{Deserialize, Serialize};

use crate::gait::position_of;

/// The stabiliser's gains and filters. `enabled: false` adds nothing, for comparison runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BalanceConfig {
    /// Whether the stabiliser adds anything.
    pub enabled: bool,
    /// Cut-off of the first-order low-pass on the gyroscope's x and y rates, Hz: the raw rate carries the
    /// servos' vibration, which a gain would feed back into the ankles.
    pub gyro_cutoff_hz: f64,
    /// Support-leg ankle pitch per unit of filtered pitch rate, rad per rad/s.
    pub ankle_pitch_gain: f64,
    /// Support-leg ankle roll per unit of filtered roll rate, rad per rad/s.
    pub ankle_roll_gain: f64,
    /// Support-leg hip pitch per unit of filtered pitch rate, rad per rad/s: a positive hip pitch extends
    /// the hip, tipping the torso back, so a positive gain holds the torso against its pitch rate (the hip
    /// strategy); 0 leaves the hips alone.
    pub hip_pitch_gain: f64,
    /// Support-leg hip roll per unit of filtered roll rate, rad per rad/s.
    pub hip_roll_gain: f64,
    /// Support-leg ankle pitch per rad of torso pitch away from its slow mean, rad/rad.
    pub torso_pitch_gain: f64,
    /// Support-leg ankle roll per rad of torso roll away from its slow mean, rad/rad.
    pub torso_roll_gain: f64,
    /// Time constant of the slow mean of the torso angles, s: tilts slower than this (a slope, the gait's
    /// own lean) are left to the lean term.
    pub reference_time_constant_s: f64,
    /// Both hips' pitch per rad of the slow mean torso pitch below `lean_target`, rad/rad: leans the torso
    /// forward on an uphill slope, back on a downhill one. 0 turns the slope lean off.
    pub lean_gain: f64,
    /// The slow mean torso pitch the lean term aims for, rad (the gait's lean on flat ground).
    pub lean_target: f64,
    /// Largest slope lean, rad.
    pub lean_limit: f64,
    /// Both legs' hip pitch per rad of torso pitch away from `lean_target`, with the ankle pitch taking
    /// the opposite so the feet stay as planned: the torso is turned about the hips against its tilt (as
    /// the hand-tuned station policy does, `calibration/data/policy_hand_tuned.json`), rad/rad.
    pub posture_pitch_gain: f64,
    /// The same turn per unit of filtered pitch rate, rad per rad/s: the damping of the posture term.
    pub posture_rate_gain: f64,
    /// Share of the support leg's feedback also given to the swing leg, 0..1: 0 is the support leg only, as
    /// SPL walks do; the swing foot's tilt would otherwise land it on its toe or heel.
    pub swing_share: f64,
    /// Largest feedback offset on any joint, rad.
    pub max_offset: f64,
}

impl Default for BalanceConfig {
    fn default() -> Self {
        BalanceConfig {
            enabled: true,
            gyro_cutoff_hz: 8.0,
            ankle_pitch_gain: 0.0,
            ankle_roll_gain: 0.0,
            hip_pitch_gain: 0.0,
            hip_roll_gain: 0.0,
            torso_pitch_gain: 0.0,
            torso_roll_gain: 0.0,
            reference_time_constant_s: 2.0,
            lean_gain: 0.0,
            lean_target: 0.05,
            lean_limit: 0.08,
            posture_pitch_gain: 0.5,
            posture_rate_gain: 0.0,
            swing_share: 0.0,
            max_offset: 0.15,
        }
    }
}

impl BalanceConfig {
    /// The stabiliser switched off: adds nothing.
    pub fn off() -> Self {
        BalanceConfig {
            enabled: false,
            ..BalanceConfig::default()
        }
    }
}

/// The stabiliser's filter state. Reset it when a walk starts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Balancer {
    /// Filtered gyroscope x (roll) and y (pitch) rates, rad/s.
    rate: [f64; 2],
    /// Slow means of the torso roll and pitch, rad; `None` until the first finite reading.
    reference: Option<[f64; 2]>,
}

impl Balancer {
    /// Forget the filters, for a new walk.
    pub fn reset(&mut self) {
        *self = Balancer::default();
    }

    /// Take one IMU reading `dt` seconds after the last; a reading or a `dt` that is not finite is skipped.
    pub fn update(&mut self, config: &BalanceConfig, dt: f64, imu: &Imu) {
        if !imu.is_finite() || !imu.gyroscope.z.is_finite() || !dt.is_finite() || dt <= 0.0 {
            return;
        }
        let rate = [f64::from(imu.gyroscope.x), f64::from(imu.gyroscope.y)];
        let angles = [f64::from(imu.angles.roll), f64::from(imu.angles.pitch)];
        let tau = 1.0 / (std::f64::consts::TAU * config.gyro_cutoff_hz.max(1e-3));
        let fast = dt / (tau + dt);
        let slow = dt / (config.reference_time_constant_s.max(dt) + dt);
        for (filtered, reading) in self.rate.iter_mut().zip(rate) {
            *filtered += fast * (reading - *filtered);
        }
        let reference = self.reference.get_or_insert(angles);
        for (mean, reading) in reference.iter_mut().zip(angles) {
            *mean += slow * (reading - *mean);
        }
    }

    /// The offsets to add to the walk's leg joints this cycle, with the support leg from `phase` (the
    /// left foot swings in the first half of a period); no phase (not walking) or `enabled: false` gives
    /// zero. Always finite, each within `max_offset` (the lean within `lean_limit`).
    pub fn offsets(&self, config: &BalanceConfig, phase: Option<&WalkPhase>, imu: &Imu) -> LegJoints<f64> {
        let zero = LegJoints::default();
        let Some(phase) = phase else {
            return zero;
        };
        if !config.enabled {
            return zero;
        }
        let [roll_rate, pitch_rate] = self.rate;
        let [roll_reference, pitch_reference] = self.reference.unwrap_or_default();
        let (roll, pitch) = if imu.is_finite() {
            (f64::from(imu.angles.roll), f64::from(imu.angles.pitch))
        } else {
            (roll_reference, pitch_reference)
        };
        let limit = config.max_offset.abs();
        let bound = |value: f64| {
            if value.is_finite() {
                value.clamp(-limit, limit)
            } else {
                0.0
            }
        };
        let ankle_pitch =
            bound(config.ankle_pitch_gain * pitch_rate + config.torso_pitch_gain * (pitch - pitch_reference));
        let ankle_roll =
            bound(config.ankle_roll_gain * roll_rate + config.torso_roll_gain * (roll - roll_reference));
        let hip_pitch = bound(config.hip_pitch_gain * pitch_rate);
        let hip_roll = bound(config.hip_roll_gain * roll_rate);
        let lean_limit = config.lean_limit.abs();
        let lean = config.lean_gain * (config.lean_target - pitch_reference);
        let lean = if lean.is_finite() {
            lean.clamp(-lean_limit, lean_limit)
        } else {
            0.0
        };
        // Torso pitched back (negative): flex the hips (negative hip pitch) to bring it forward again.
        let posture = bound(
            config.posture_pitch_gain * (pitch - config.lean_target) + config.posture_rate_gain * pitch_rate,
        );
        let support = if position_of(phase) < 0.5 {
            Side::Right
        } else {
            Side::Left
        };
        let share = if config.swing_share.is_finite() {
            config.swing_share.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let mut offsets = zero;
        for (side, leg) in [(Side::Left, &mut offsets.left), (Side::Right, &mut offsets.right)] {
            let weight = if side == support { 1.0 } else { share };
            leg.ankle_pitch = weight * ankle_pitch;
            leg.ankle_roll = weight * ankle_roll;
            // A positive hip pitch extends the hip, which tips the torso back: the lean goes the other way.
            leg.hip_pitch = weight * hip_pitch - lean + posture;
            leg.ankle_pitch -= posture;
            leg.hip_roll = weight * hip_roll;
        }
        offsets
    }
}

#[cfg(test)]
#[path = "balance_tests.rs"]
mod tests;
