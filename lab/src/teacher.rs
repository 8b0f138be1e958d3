//! The teacher who sees the robot: a scripted demonstrator that watches the simulated robot's true state
//! (centre of mass, its velocity, the walk's phase, the torso) the way a person beside the robot watches
//! it move, and corrects with foot placement and hips, through a human's reaction delay, perception noise
//! and a lagging, trembling hand.
//!
//! It is the only code in the project's correction pipeline that reads simulator truth; the policies it
//! teaches read only the robot's own sensors (`control::policy`). What it sees and does, in order:
//!
//! 1. **Delay.** Every cycle it stores what a person would see: the centre of mass, the torso's heading and
//!    pitch, the walk phase. It answers what it saw [`TeacherConfig::reaction_delay`] ago (250 ms, a
//!    visual reaction time).
//! 2. **What a normal step looks like.** Walking makes the centre of mass sway and surge every period.
//!    A person who has watched the robot walk knows that pattern, so the teacher keeps the centre of
//!    mass's velocity, in the robot's heading frame, averaged per phase of the walk (32 bins, each an
//!    exponential mean over about 20 periods). A push shows as the deviation from it.
//! 3. **Noise.** The velocity it sees carries Gaussian noise ([`TeacherConfig::velocity_noise`]).
//! 4. **Foot placement, capture-point style.** The next swing foot goes where the deviation would carry
//!    the centre of mass: `gain · Δv / ω` with `ω = √(g / h)` at the centre of mass's height, forward and
//!    sideways, bounded by the protocol's limits.
//! 5. **Hips.** The same answer to the torso's true pitch as the scripted demonstrator's default
//!    (0.5 rad of hip pitch per rad, at most γ = 0.1 rad), seen with the same delay.
//! 6. **Hand.** Both answers pass an 80 ms first-order lag and gain tremor (σ = 3 % of the range), as a
//!    hand on a pad would.
//!
//! What it cannot capture of a person: anticipation from experience of this robot's particular falls,
//! judgement that changes over a session (fatigue, learning), attention that lapses, views from one side
//! only (a person misjudges motion along the line of sight), and the coupling between two hands on one
//! pad. It sees the phase average after about 20 periods of watching, where a person needs longer.

use std::collections::VecDeque;
use std::time::Duration;

use control::demonstrator::NormalNoise;
use control::policy::PAPER_GAMMA;
use protocol::placement::{MAXIMUM_FORWARD_PLACEMENT, MAXIMUM_SIDEWAYS_PLACEMENT};
use protocol::{FootPlacement, HipCorrection, SensorFrame};
use session::lockstep::walk::{Corrector, Demonstration};
use sim::GroundTruth;

/// Standard gravity, m/s².
const GRAVITY: f64 = 9.81;

/// Phase bins of the teacher's picture of a normal step.
const PHASE_BINS: usize = 32;

/// How the teacher sees and answers.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TeacherConfig {
    /// Seed of the perception noise and the tremor.
    pub seed: u64,
    /// Visual reaction time.
    pub reaction_delay: Duration,
    /// Standard deviation of the centre-of-mass velocity it perceives, m/s.
    pub velocity_noise: f64,
    /// Fraction of the capture-point displacement it steps, forward.
    pub forward_gain: f64,
    /// The same, sideways.
    pub sideways_gain: f64,
    /// Hip pitch per radian of true torso pitch, rad/rad (bounded to ±γ).
    pub pitch_gain: f64,
    /// Time constant of the hand's lag.
    pub hand_time_constant: Duration,
    /// Tremor, as a fraction of each output's range.
    pub tremor: f64,
}

impl Default for TeacherConfig {
    fn default() -> Self {
        TeacherConfig {
            seed: 1,
            reaction_delay: Duration::from_millis(250),
            velocity_noise: 0.02,
            forward_gain: 1.0,
            sideways_gain: 1.0,
            pitch_gain: 0.5,
            hand_time_constant: Duration::from_millis(80),
            tremor: 0.03,
        }
    }
}

/// What the teacher saw on one cycle.
#[derive(Debug, Clone, Copy)]
struct Sight {
    time: f64,
    centre_of_mass: [f64; 3],
    yaw: f64,
    pitch: f64,
    phase_bin: Option<usize>,
}

/// The teacher. See the module documentation.
#[derive(Debug, Clone)]
pub struct Teacher {
    config: TeacherConfig,
    sights: VecDeque<Sight>,
    /// Mean heading-frame velocity (forward, left) per phase bin, and whether the bin has been seen.
    normal: [([f64; 2], bool); PHASE_BINS],
    noise: NormalNoise,
    hand: [f64; 3],
    last_time: Option<f64>,
}

impl Teacher {
    /// A teacher that has not watched anything yet.
    pub fn new(config: TeacherConfig) -> Teacher {
        Teacher {
            config,
            sights: VecDeque::new(),
            normal: [([0.0; 2], false); PHASE_BINS],
            noise: NormalNoise::new(config.seed ^ 0x7EAC_4E12),
            hand: [0.0; 3],
            last_time: None,
        }
    }

    /// Watch one cycle and answer: hip pitch correction (both hips, rad) and the foot placement.
    pub fn observe(&mut self, frame: &SensorFrame, truth: &GroundTruth) -> (HipCorrection, FootPlacement) {
        let time = truth.time.as_secs_f64();
        let phase_bin = frame.phase.map(|phase| {
            let position = (f64::from(phase.index) + f64::from(phase.fraction).clamp(0.0, 1.0))
                / f64::from(phase.phase_count.max(1));
            ((position * PHASE_BINS as f64) as usize).min(PHASE_BINS - 1)
        });
        self.sights.push_back(Sight {
            time,
            centre_of_mass: truth.centre_of_mass,
            yaw: truth.torso.yaw,
            pitch: truth.torso.pitch,
            phase_bin,
        });
        let delay = self.config.reaction_delay.as_secs_f64();
        // Keep the delayed sight and the four cycles before it (for its velocity).
        while self.sights.len() > 2 && self.sights[1].time <= time - delay - 0.05 {
            self.sights.pop_front();
        }
        let aim = self.aim(time - delay);
        let dt = self.last_time.map_or(0.0, |last| (time - last).max(0.0));
        self.last_time = Some(time);
        let hand = self.config.hand_time_constant.as_secs_f64();
        let follow = if hand > 0.0 { (dt / hand).min(1.0) } else { 1.0 };
        let ranges = [
            f64::from(PAPER_GAMMA),
            f64::from(MAXIMUM_FORWARD_PLACEMENT),
            f64::from(MAXIMUM_SIDEWAYS_PLACEMENT),
        ];
        for (held, target) in self.hand.iter_mut().zip(aim) {
            *held += (target - *held) * follow;
        }
        let mut out = [0.0f64; 3];
        for (index, value) in out.iter_mut().enumerate() {
            let tremor = self.config.tremor * ranges[index] * self.noise.sample();
            *value = (self.hand[index] + tremor).clamp(-ranges[index], ranges[index]);
        }
        let hips = HipCorrection {
            left_pitch: out[0] as f32,
            right_pitch: out[0] as f32,
            ..HipCorrection::default()
        };
        let feet = FootPlacement {
            forward: out[1] as f32,
            left: out[2] as f32,
        };
        (hips, feet)
    }

    /// What the teacher aims for, answering what it saw at `seen` (simulated seconds): hip pitch and the
    /// placement forward and left. Zero until it has seen that far back.
    fn aim(&mut self, seen: f64) -> [f64; 3] {
        let Some(position) = self.sights.iter().rposition(|sight| sight.time <= seen) else {
            return [0.0; 3];
        };
        let now = self.sights[position];
        let pitch =
            (self.config.pitch_gain * now.pitch).clamp(-f64::from(PAPER_GAMMA), f64::from(PAPER_GAMMA));
        let Some(before) = position.checked_sub(4).map(|index| self.sights[index]) else {
            return [pitch, 0.0, 0.0];
        };
        let span = now.time - before.time;
        if span <= 0.0 {
            return [pitch, 0.0, 0.0];
        }
        let world = [
            (now.centre_of_mass[0] - before.centre_of_mass[0]) / span,
            (now.centre_of_mass[1] - before.centre_of_mass[1]) / span,
        ];
        let (sin, cos) = now.yaw.sin_cos();
        let heading = [
            cos * world[0] + sin * world[1] + self.config.velocity_noise * self.noise.sample(),
            -sin * world[0] + cos * world[1] + self.config.velocity_noise * self.noise.sample(),
        ];
        let Some(bin) = now.phase_bin else {
            return [pitch, 0.0, 0.0];
        };
        let (normal, seen_before) = &mut self.normal[bin];
        if !*seen_before {
            *normal = heading;
            *seen_before = true;
        }
        let deviation = [heading[0] - normal[0], heading[1] - normal[1]];
        for (mean, value) in normal.iter_mut().zip(heading) {
            *mean += 0.05 * (value - *mean);
        }
        let height = now.centre_of_mass[2].max(0.1);
        let omega = (GRAVITY / height).sqrt();
        [
            pitch,
            self.config.forward_gain * deviation[0] / omega,
            self.config.sideways_gain * deviation[1] / omega,
        ]
    }
}

/// One cycle of a taught walk, as the learner is trained on it: the robot's own smoothed IMU and the
/// action to imitate (the policy's own output plus the teacher's correction on top).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TaughtSample {
    /// Simulated time, s.
    pub time: f64,
    /// The smoothed IMU, as the agent evaluates policies on it.
    pub imu: protocol::Imu,
    /// The total hip pitch to imitate, rad.
    pub hip_pitch: f32,
    /// The total foot placement to imitate, m.
    pub feet: FootPlacement,
}

/// The teacher as a lockstep corrector on top of a policy that runs on the robot: it demonstrates, and
/// records each cycle's sample for learning.
pub struct TeacherCorrector<'a> {
    teacher: Teacher,
    /// The policy the robot runs this round, evaluated here on the same smoothed IMU for the labels.
    policy: Option<&'a protocol::CorrectionPolicy>,
    smoother: control::smoothing::ImuSmoother,
    /// Every cycle's sample while walking.
    pub samples: Vec<TaughtSample>,
}

impl<'a> TeacherCorrector<'a> {
    /// A teacher correcting on top of `policy` (`None`: open-loop).
    pub fn new(config: TeacherConfig, policy: Option<&'a protocol::CorrectionPolicy>) -> Self {
        TeacherCorrector {
            teacher: Teacher::new(config),
            policy,
            smoother: control::smoothing::ImuSmoother::default(),
            samples: Vec::new(),
        }
    }
}

impl Corrector for TeacherCorrector<'_> {
    fn correction(&mut self, _frame: &SensorFrame) -> Option<HipCorrection> {
        None
    }

    fn demonstrate(&mut self, frame: &SensorFrame, truth: &GroundTruth) -> Demonstration {
        let imu = self.smoother.push(&frame.imu);
        let (hips, feet) = self.teacher.observe(frame, truth);
        if frame.phase.is_some() {
            let (own_hips, own_feet) = match self.policy {
                Some(policy) => (
                    control::policy::evaluate(policy, &imu, frame.sequence),
                    control::policy::evaluate_feet(policy, &imu, frame.sequence),
                ),
                None => (HipCorrection::default(), FootPlacement::ZERO),
            };
            self.samples.push(TaughtSample {
                time: truth.time.as_secs_f64(),
                imu,
                hip_pitch: own_hips.left_pitch + hips.left_pitch,
                feet: own_feet.plus(feet).bounded(),
            });
        }
        Demonstration {
            hips: Some(hips),
            feet: Some(feet),
        }
    }
}
