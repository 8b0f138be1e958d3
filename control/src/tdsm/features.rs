//! What a TDSM network sees: which sensor signals, how many delayed samples of each, and at what period.
//!
//! The paper's networks take K = 7 IMU signals (AngX, AngY, GyrX, GyrY, AccX, AccY, AccZ) at N = 3
//! consecutive 0.1 s samples, 21 inputs. The signal list is open: measured leg-joint angles and an
//! indicator of the active gait can be added, which is how a model stays right after the station has
//! switched to a slope-compensating gait (see `docs/tdsm.md`).

use std::time::Duration;

use protocol::{GaitTag, Leg, SensorFrame, Side};
use serde::{Deserialize, Serialize};

/// The most inputs a network may have (K·N); inference keeps its activations on the stack up to this size.
pub const MAX_INPUTS: usize = 128;

/// The most delayed samples a feature spec may ask for.
pub const MAX_DELAYS: usize = 16;

/// One joint of a leg, for [`Signal::MeasuredLegJoint`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[allow(missing_docs)]
pub enum LegJoint {
    HipRoll,
    HipPitch,
    KneePitch,
    AnklePitch,
    AnkleRoll,
}

impl LegJoint {
    fn of(self, leg: &Leg<f32>) -> f32 {
        match self {
            LegJoint::HipRoll => leg.hip_roll,
            LegJoint::HipPitch => leg.hip_pitch,
            LegJoint::KneePitch => leg.knee_pitch,
            LegJoint::AnklePitch => leg.ankle_pitch,
            LegJoint::AnkleRoll => leg.ankle_roll,
        }
    }
}

/// One sensor signal a network reads, in SI units.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Signal {
    /// Torso roll from the IMU board (the paper's AngX), rad.
    AngleX,
    /// Torso pitch from the IMU board (AngY), rad.
    AngleY,
    /// Angular rate about X (GyrX), rad/s.
    GyroscopeX,
    /// Angular rate about Y (GyrY), rad/s.
    GyroscopeY,
    /// Angular rate about Z, rad/s (the paper's robot had no Z gyroscope).
    GyroscopeZ,
    /// Specific force along X (AccX), m/s².
    AccelerometerX,
    /// Specific force along Y (AccY), m/s².
    AccelerometerY,
    /// Specific force along Z (AccZ), m/s², LoLA sign (≈ −9.8 upright).
    AccelerometerZ,
    /// A measured leg-joint angle, rad.
    MeasuredLegJoint {
        /// Which leg.
        side: Side,
        /// Which joint.
        joint: LegJoint,
    },
    /// The loaded soles' pitch against gravity, rad, positive toes up ([`super::loaded_sole_tilt`]): the
    /// torso's tilt with the leg chain's rotation added, so the torso's sway cancels and the slope is left.
    SolePitch,
    /// The loaded soles' roll against gravity, rad, positive left edge up ([`super::loaded_sole_tilt`]).
    SoleRoll,
    /// 1 while the agent runs the gait with this tag, 0 otherwise: tells the network which compensation
    /// the gait is applying, so a compensated slope is not mistaken for flat ground.
    ActiveGait(GaitTag),
}

impl Signal {
    /// The paper's seven signals, in its order.
    pub const PAPER: [Signal; 7] = [
        Signal::AngleX,
        Signal::AngleY,
        Signal::GyroscopeX,
        Signal::GyroscopeY,
        Signal::AccelerometerX,
        Signal::AccelerometerY,
        Signal::AccelerometerZ,
    ];

    /// This signal's value in a frame (NaN passes through: the delay line checks for it).
    pub fn read(self, frame: &SensorFrame) -> f64 {
        let imu = &frame.imu;
        let value = match self {
            Signal::AngleX => imu.angles.roll,
            Signal::AngleY => imu.angles.pitch,
            Signal::GyroscopeX => imu.gyroscope.x,
            Signal::GyroscopeY => imu.gyroscope.y,
            Signal::GyroscopeZ => imu.gyroscope.z,
            Signal::AccelerometerX => imu.accelerometer.x,
            Signal::AccelerometerY => imu.accelerometer.y,
            Signal::AccelerometerZ => imu.accelerometer.z,
            Signal::MeasuredLegJoint { side, joint } => joint.of(frame.position.legs.side(side)),
            Signal::SolePitch => return super::loaded_sole_tilt(frame).pitch,
            Signal::SoleRoll => return super::loaded_sole_tilt(frame).roll,
            Signal::ActiveGait(tag) => {
                if frame.agent.gait == tag {
                    1.0
                } else {
                    0.0
                }
            }
        };
        f64::from(value)
    }
}

/// Why a feature spec is unusable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FeatureSpecError {
    /// No signals at all.
    #[error("feature spec field `signals` is empty")]
    NoSignals,
    /// A signal appears twice.
    #[error("feature spec field `signals` lists {signal:?} twice")]
    DuplicateSignal {
        /// The repeated signal.
        signal: Signal,
    },
    /// Delays outside 1..=MAX_DELAYS.
    #[error("feature spec field `delays` is {delays}, expected 1..={MAX_DELAYS}")]
    Delays {
        /// The value given.
        delays: usize,
    },
    /// K·N above MAX_INPUTS.
    #[error("feature spec has {inputs} inputs (signals × delays), at most {MAX_INPUTS} are supported")]
    TooManyInputs {
        /// K·N.
        inputs: usize,
    },
    /// A zero sample period.
    #[error("feature spec field `sample_period` is {period:?}, expected more than zero")]
    SamplePeriod {
        /// The value given.
        period: Duration,
    },
    /// No classifier slots.
    #[error("feature spec field `slot_count` is 0, expected at least 1")]
    SlotCount,
    /// A gait period that is zero or shorter than one sample.
    #[error("feature spec field `gait_period` is {period:?}, expected at least one sample period")]
    GaitPeriod {
        /// The value given.
        period: Duration,
    },
}

/// How one delayed sample is taken from the frames of its `sample_period`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sampling {
    /// The one frame at the sample instant (the paper's taps; what model files without the field mean).
    #[default]
    Instant,
    /// The mean of every frame since the previous sample (about 8 at 83 Hz and 0.1 s): an anti-aliasing
    /// box filter that divides white sensor noise by about √8 and keeps the gait's slow signature.
    BinMean,
}

/// The inputs of every network in a model: K signals × N delays, sampled every `sample_period`, one
/// network per slot of a walk period divided into `slot_count` equal slots of time.
///
/// Slots are the model's own grid, not the gait's interpolation phases: a slot ends every
/// `gait_period / slot_count` whatever the gait's `phase_count`, and its window is the last N samples,
/// which may come from earlier slots (docs/tdsm.md, "Slots and timing").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FeatureSpec {
    /// The K signals, in input order.
    pub signals: Vec<Signal>,
    /// N: how many consecutive samples of each signal (1 is the conventional network).
    pub delays: usize,
    /// Time between samples.
    pub sample_period: Duration,
    /// Classifier slots per walk period, one network each (`phase_count` in files written before slots
    /// were decoupled from the gait's phases, when both were 32).
    #[serde(alias = "phase_count")]
    pub slot_count: u16,
    /// The gait period the model was trained at; loading checks it against the gait's, and the delay
    /// line against the stream's. `None` (files written before the field existed) checks nothing.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gait_period: Option<Duration>,
    /// How each sample is taken from the frames of its period.
    #[serde(default)]
    pub sampling: Sampling,
}

impl Default for FeatureSpec {
    /// The paper's spec: 7 IMU signals, 3 delays, 0.1 s, 32 slots of a 12.8 s period, instant samples.
    fn default() -> Self {
        FeatureSpec {
            signals: Signal::PAPER.to_vec(),
            delays: 3,
            sample_period: Duration::from_millis(100),
            slot_count: 32,
            gait_period: Some(PAPER_GAIT_PERIOD),
            sampling: Sampling::Instant,
        }
    }
}

/// The TDSM paper's gait period: 64 samples of 0.1 s.
pub const PAPER_GAIT_PERIOD: Duration = Duration::from_millis(12_800);

impl FeatureSpec {
    /// K·N, the width of a network's input layer.
    pub fn input_count(&self) -> usize {
        self.signals.len() * self.delays
    }

    /// The same spec with another number of delays (1 gives the conventional network).
    pub fn with_delays(&self, delays: usize) -> FeatureSpec {
        FeatureSpec {
            delays,
            ..self.clone()
        }
    }

    /// Check the spec's invariants.
    pub fn validate(&self) -> Result<(), FeatureSpecError> {
        if self.signals.is_empty() {
            return Err(FeatureSpecError::NoSignals);
        }
        for (index, signal) in self.signals.iter().enumerate() {
            if self.signals[..index].contains(signal) {
                return Err(FeatureSpecError::DuplicateSignal { signal: *signal });
            }
        }
        if self.delays == 0 || self.delays > MAX_DELAYS {
            return Err(FeatureSpecError::Delays { delays: self.delays });
        }
        if self.input_count() > MAX_INPUTS {
            return Err(FeatureSpecError::TooManyInputs {
                inputs: self.input_count(),
            });
        }
        if self.sample_period.is_zero() {
            return Err(FeatureSpecError::SamplePeriod {
                period: self.sample_period,
            });
        }
        if self.slot_count == 0 {
            return Err(FeatureSpecError::SlotCount);
        }
        if let Some(period) = self.gait_period
            && period < self.sample_period
        {
            return Err(FeatureSpecError::GaitPeriod { period });
        }
        Ok(())
    }

    /// How long one slot lasts, when the model knows its gait period.
    pub fn slot_duration(&self) -> Option<Duration> {
        self.gait_period
            .map(|period| period / u32::from(self.slot_count.max(1)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_the_papers_twenty_one_inputs() {
        let spec = FeatureSpec::default();
        assert_eq!(spec.input_count(), 21);
        assert_eq!(spec.validate(), Ok(()));
        assert_eq!(spec.with_delays(1).input_count(), 7);
    }

    #[test]
    fn invalid_specs_are_named() {
        let mut spec = FeatureSpec::default();
        spec.signals.push(Signal::AngleY);
        assert!(spec.validate().unwrap_err().to_string().contains("AngleY"));
        let spec = FeatureSpec {
            delays: 0,
            ..FeatureSpec::default()
        };
        assert!(spec.validate().unwrap_err().to_string().contains("`delays` is 0"));
        let spec = FeatureSpec {
            delays: 16,
            signals: Signal::PAPER
                .iter()
                .chain(&[Signal::GyroscopeZ, Signal::ActiveGait(GaitTag::Uphill)])
                .copied()
                .collect(),
            ..FeatureSpec::default()
        };
        assert!(matches!(
            spec.validate(),
            Err(FeatureSpecError::TooManyInputs { inputs: 144 })
        ));
    }

    #[test]
    fn signals_read_the_frame() {
        let mut frame = SensorFrame::default();
        frame.imu.angles.pitch = 0.25;
        frame.position.legs.right.ankle_pitch = -0.5;
        frame.agent.gait = GaitTag::Uphill;
        assert_eq!(Signal::AngleY.read(&frame), 0.25);
        let ankle = Signal::MeasuredLegJoint {
            side: Side::Right,
            joint: LegJoint::AnklePitch,
        };
        assert_eq!(ankle.read(&frame), -0.5);
        assert_eq!(Signal::ActiveGait(GaitTag::Uphill).read(&frame), 1.0);
        assert_eq!(Signal::ActiveGait(GaitTag::Flat).read(&frame), 0.0);
    }
    #[test]
    fn a_spec_without_sampling_reads_as_instant_samples() {
        let mut value = serde_json::to_value(FeatureSpec {
            sampling: Sampling::BinMean,
            ..FeatureSpec::default()
        })
        .unwrap();
        assert_eq!(value["sampling"], "bin_mean");
        value.as_object_mut().unwrap().remove("sampling");
        let spec: FeatureSpec = serde_json::from_value(value).unwrap();
        assert_eq!(spec.sampling, Sampling::Instant);
    }
}
