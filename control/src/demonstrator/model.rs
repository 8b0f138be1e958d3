//! The demonstrator's reaction model: delayed view of the torso tilt, dead zone, proportional answer,
//! noisy and lagging hand.

use std::time::Duration;

use protocol::{Imu, TorsoAngles};
use serde::{Deserialize, Serialize};

use super::noise::NormalNoise;

/// How many past observations are kept. At the 83 Hz body rate this covers 6 s; at a 1 kHz simulator rate
/// still 512 ms, above the longest sensible reaction delay.
const HISTORY: usize = 512;

/// The default pitch gain, handle units per radian: through γ = 0.1 a hip pitch of 0.5 rad per rad of
/// torso pitch. Without delay 0.5–1.0 rad/rad prevents most push falls; with the 250 ms reaction delay
/// 0.5 is the most that stays stable (0.75 and 1.0 oscillate and fall in every session), see
/// docs/experiments/torso-feedback-gains.md.
pub const PITCH_GAIN: f32 = 5.0;

/// The default perception time constant (docs/experiments/demonstrator-pitch-gain.md).
pub const PERCEPTION_TIME_CONSTANT: Duration = Duration::from_millis(0);

/// One virtual handle: roll (positive = rolled right) and pitch (positive = tilted forward), in −1..1.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct HandleTilt {
    /// Roll, −1..1, positive to the right.
    pub roll: f32,
    /// Pitch, −1..1, positive forward.
    pub pitch: f32,
}

/// Both handles: left (the paper's Nunchuk) and right (the Wiimote).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct HandleTilts {
    /// Left handle: corrects the left half of the robot.
    pub left: HandleTilt,
    /// Right handle: corrects the right half.
    pub right: HandleTilt,
}

/// The demonstrator's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DemonstratorConfig {
    /// How late the demonstrator sees the torso.
    pub reaction_delay: Duration,
    /// Handle units per radian of sideways tilt (roll) beyond the dead zone.
    pub roll_gain: f32,
    /// Handle units per radian of forward/backward tilt (pitch) beyond the dead zone.
    pub pitch_gain: f32,
    /// Tilts smaller than this (rad) get no answer.
    pub dead_zone: f32,
    /// Pitch beyond which a lean counts as real and is answered harder (rad): a person lets the walk's own
    /// wobble go and pushes against a real topple.
    pub push_threshold: f32,
    /// Extra handle units per radian of pitch beyond `push_threshold` (0: the answer stays proportional).
    pub push_gain: f32,
    /// Handle units per rad/s of torso pitch rate (the gyroscope's Y axis), seen with the same delay: a
    /// person sees the robot start to topple, not only how far it leans (0: angle only).
    pub pitch_rate_gain: f32,
    /// Standard deviation of the hand's noise, handle units.
    pub noise: f32,
    /// Time constant of the hand's first-order lag.
    pub hand_time_constant: Duration,
    /// Time constant of the first-order low-pass through which the demonstrator perceives the tilt: a person
    /// watching a walking robot sees its lean, not each step's wobble (zero: sees every wobble).
    pub perception_time_constant: Duration,
    /// Seed of the noise.
    pub seed: u64,
}

impl Default for DemonstratorConfig {
    fn default() -> Self {
        DemonstratorConfig {
            reaction_delay: Duration::from_millis(250),
            // docs/experiments/torso-feedback-gains.md: hip feedback on torso pitch prevents the push falls,
            // feedback on roll (either sign) causes more of them, so a competent operator answers pitch only.
            roll_gain: 0.0,
            pitch_gain: PITCH_GAIN,
            dead_zone: 0.01,
            push_threshold: 0.0,
            push_gain: 0.0,
            pitch_rate_gain: 0.0,
            noise: 0.03,
            hand_time_constant: Duration::from_millis(80),
            perception_time_constant: PERCEPTION_TIME_CONSTANT,
            seed: 1,
        }
    }
}

/// A demonstrator parameter that cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("demonstrator field `{field}` is {value}: {problem}")]
pub struct DemonstratorError {
    /// The field.
    pub field: &'static str,
    /// Its value, printed.
    pub value: String,
    /// What is wrong.
    pub problem: &'static str,
}

impl DemonstratorConfig {
    /// Check every field.
    pub fn validate(&self) -> Result<(), DemonstratorError> {
        let error = |field, value: String, problem| {
            Err(DemonstratorError {
                field,
                value,
                problem,
            })
        };
        if self.reaction_delay > Duration::from_secs(2) {
            return error(
                "reaction_delay",
                format!("{:?}", self.reaction_delay),
                "must be at most 2 s",
            );
        }
        for (field, gain) in [("roll_gain", self.roll_gain), ("pitch_gain", self.pitch_gain)] {
            if !(gain.is_finite() && gain >= 0.0) {
                return error(field, gain.to_string(), "must be finite and not negative");
            }
        }
        for (field, value) in [
            ("push_threshold", self.push_threshold),
            ("push_gain", self.push_gain),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return error(field, value.to_string(), "must be finite and not negative");
            }
        }
        if !self.pitch_rate_gain.is_finite() {
            return error(
                "pitch_rate_gain",
                self.pitch_rate_gain.to_string(),
                "must be finite",
            );
        }
        if !(self.dead_zone.is_finite() && self.dead_zone >= 0.0) {
            return error(
                "dead_zone",
                self.dead_zone.to_string(),
                "must be finite and not negative",
            );
        }
        if self.perception_time_constant > Duration::from_secs(5) {
            return error(
                "perception_time_constant",
                format!("{:?}", self.perception_time_constant),
                "must be at most 5 s",
            );
        }
        if !(self.noise.is_finite() && self.noise >= 0.0) {
            return error("noise", self.noise.to_string(), "must be finite and not negative");
        }
        Ok(())
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Observation {
    time: Duration,
    angles: TorsoAngles,
    pitch_rate: f32,
}

/// The scripted demonstrator. Feed it every sensor reading with its time; it answers with handle tilts.
#[derive(Debug, Clone, PartialEq)]
pub struct Demonstrator {
    config: DemonstratorConfig,
    history: Box<[Observation; HISTORY]>,
    next: usize,
    stored: usize,
    hand: HandleTilts,
    last_time: Option<Duration>,
    perceived: Option<TorsoAngles>,
    noise: NormalNoise,
}

impl Demonstrator {
    /// A demonstrator with the given parameters.
    pub fn new(config: DemonstratorConfig) -> Result<Self, DemonstratorError> {
        config.validate()?;
        Ok(Demonstrator {
            config,
            history: Box::new([Observation::default(); HISTORY]),
            next: 0,
            stored: 0,
            hand: HandleTilts::default(),
            last_time: None,
            perceived: None,
            noise: NormalNoise::new(config.seed),
        })
    }

    /// The parameters.
    pub fn config(&self) -> &DemonstratorConfig {
        &self.config
    }

    /// See the torso at `time` and return the handle tilts. Times must not go backwards; a reading that does
    /// or whose angles are not finite is not remembered (the hand just keeps moving toward its last aim).
    /// Allocation-free.
    pub fn observe(&mut self, time: Duration, imu: &Imu) -> HandleTilts {
        let in_order = self.last_time.is_none_or(|last| time >= last);
        let elapsed = match self.last_time {
            Some(last) if time > last => time - last,
            Some(_) => Duration::ZERO,
            None => Duration::ZERO,
        };
        if in_order && imu.angles.roll.is_finite() && imu.angles.pitch.is_finite() {
            let angles = self.perceive(imu.angles, elapsed);
            // A gyroscope glitch must not hide the lean, so it only drops the rate term.
            let pitch_rate = if imu.gyroscope.y.is_finite() {
                imu.gyroscope.y
            } else {
                0.0
            };
            self.history[self.next] = Observation {
                time,
                angles,
                pitch_rate,
            };
            self.next = (self.next + 1) % HISTORY;
            self.stored = (self.stored + 1).min(HISTORY);
        }
        if in_order {
            self.last_time = Some(time);
        }
        let aim = match self.seen_at(time.saturating_sub(self.config.reaction_delay)) {
            Some(observation) => self.answer(observation),
            None => HandleTilts::default(),
        };
        self.move_hand(aim, elapsed)
    }

    /// The perceived lean after seeing `angles`, `elapsed` after the previous reading (the first reading is
    /// taken as it is).
    fn perceive(&mut self, angles: TorsoAngles, elapsed: Duration) -> TorsoAngles {
        let tau = self.config.perception_time_constant.as_secs_f32();
        let perceived = match self.perceived {
            Some(previous) if tau > 0.0 => {
                let follow = 1.0 - (-elapsed.as_secs_f32() / tau).exp();
                TorsoAngles {
                    roll: previous.roll + (angles.roll - previous.roll) * follow,
                    pitch: previous.pitch + (angles.pitch - previous.pitch) * follow,
                }
            }
            _ => angles,
        };
        self.perceived = Some(perceived);
        perceived
    }

    /// The newest observation no later than `time`; the oldest one kept if the history does not reach back
    /// that far; nothing before the first observation old enough.
    fn seen_at(&self, time: Duration) -> Option<Observation> {
        let mut oldest = None;
        for back in 1..=self.stored {
            let observation = self.history[(self.next + HISTORY - back) % HISTORY];
            if observation.time <= time {
                return Some(observation);
            }
            oldest = Some(observation);
        }
        if self.stored == HISTORY { oldest } else { None }
    }

    /// How hard to answer `tilt` (before the sign): `gain` beyond the dead zone, plus `push_gain` beyond
    /// `push_threshold`.
    fn lean_answer(tilt: f32, gain: f32, dead_zone: f32, push_gain: f32, push_threshold: f32) -> f32 {
        let magnitude = tilt.abs();
        gain * (magnitude - dead_zone).max(0.0) + push_gain * (magnitude - push_threshold).max(0.0)
    }

    fn answer(&self, observation: Observation) -> HandleTilts {
        let config = &self.config;
        let roll = observation.angles.roll;
        let pitch = observation.angles.pitch;
        let roll_answer = Self::lean_answer(roll, config.roll_gain, config.dead_zone, 0.0, 0.0);
        let pitch_answer = Self::lean_answer(
            pitch,
            config.pitch_gain,
            config.dead_zone,
            config.push_gain,
            config.push_threshold,
        );
        let handle = HandleTilt {
            roll: (-roll_answer * roll.signum()).clamp(-1.0, 1.0),
            pitch: (-pitch_answer * pitch.signum() - config.pitch_rate_gain * observation.pitch_rate)
                .clamp(-1.0, 1.0),
        };
        HandleTilts {
            left: handle,
            right: handle,
        }
    }

    fn move_hand(&mut self, aim: HandleTilts, elapsed: Duration) -> HandleTilts {
        let tau = self.config.hand_time_constant.as_secs_f32();
        let follow = if tau > 0.0 {
            1.0 - (-elapsed.as_secs_f32() / tau).exp()
        } else {
            1.0
        };
        let lag = |current: f32, target: f32| current + (target - current) * follow;
        self.hand = HandleTilts {
            left: HandleTilt {
                roll: lag(self.hand.left.roll, aim.left.roll),
                pitch: lag(self.hand.left.pitch, aim.left.pitch),
            },
            right: HandleTilt {
                roll: lag(self.hand.right.roll, aim.right.roll),
                pitch: lag(self.hand.right.pitch, aim.right.pitch),
            },
        };
        // The tremor is added to the output only, not to the hand's state, so a still hand jitters around its
        // aim instead of drifting away from it.
        let noise = f64::from(self.config.noise);
        let mut tremble = |value: f32| (value + (noise * self.noise.sample()) as f32).clamp(-1.0, 1.0);
        HandleTilts {
            left: HandleTilt {
                roll: tremble(self.hand.left.roll),
                pitch: tremble(self.hand.left.pitch),
            },
            right: HandleTilt {
                roll: tremble(self.hand.right.roll),
                pitch: tremble(self.hand.right.pitch),
            },
        }
    }
}
