//! Getting up after a fall: a keyframe motion for lying on the front and one for lying on the back, as
//! SPL teams do it, started by the operator and checked while it runs.
//!
//! A motion is a table of [`Keyframe`]s: a symmetric target pose for the legs, arms and head (the right
//! side mirrors the left), the time to reach it from the previous one (smoothstep, so every phase starts
//! and ends at rest), the stiffness of legs and arms during that phase, and optionally a checkpoint: the
//! largest torso tilt from vertical that the IMU may read when the phase ends. A torso that does not
//! follow (the tilt not decreasing by a checkpoint, or past [`GetUpConfig::abort_tilt`] at any time) ends
//! the motion: the executor then drops to a soft hold and relaxes, lying, as after a fall. The tables are
//! [`FRONT`] and [`BACK`] in [`keyframes`]; which one runs is chosen from the IMU's pitch
//! ([`lying_side`]), never from anything else. The last keyframe of each is a crouch near the
//! stand; the executor then moves to the stand pose over its ordinary stand transition. Stepping a motion
//! allocates nothing: the tables are `'static` and the state is a few numbers.
//!
//! The rules around it (arming a lying robot admits only `GetUp`, `Disarm`, `EmergencyStop` and `Relax`;
//! the emergency stop, the watchdog, a critical joint and a stop signal interrupt it) live in the executor
//! and are written down in docs/agent.md, "Getting up". Success rates in the simulator are in
//! docs/experiments/getup.md.

pub mod keyframes;

use std::time::Duration;

use protocol::{Actuation, Arm, Imu, Joints, Leg, LegJoints};

pub use keyframes::{BACK, FRONT};
pub use protocol::LyingSide;

/// One side's limbs in a keyframe, written as for the left side (the right side's values are mirrored
/// from these the same way as a symmetric pose's: hip and ankle roll negated, the arm through
/// [`nao::poses::mirror_arm`]), so that "the same numbers" means "the same posture" on either side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SidePose {
    /// The leg, rad.
    pub leg: Leg<f32>,
    /// The arm, rad.
    pub arm: Arm<f32>,
}

/// A keyframe's target pose: symmetric (the right side mirrors the left) unless [`KeyPose::right`]
/// gives the right side its own posture, as a roll needs (one arm and leg push while the other tuck).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyPose {
    /// HipYawPitch (one motor for both hips), rad.
    pub hip_yaw_pitch: f32,
    /// The left leg, rad (the right leg takes the same values with hip and ankle roll mirrored, unless
    /// `right` is given).
    pub leg: Leg<f32>,
    /// The left arm, rad (mirrored with [`nao::poses::mirror_arm`] unless `right` is given).
    pub arm: Arm<f32>,
    /// HeadPitch, rad (head yaw stays 0).
    pub head_pitch: f32,
    /// The right side's own posture, written as for the left side ([`SidePose`]); `None`: the right
    /// mirrors `leg` and `arm`.
    pub right: Option<SidePose>,
}

impl KeyPose {
    /// The right side's posture, in the left side's convention.
    pub fn right_side(&self) -> SidePose {
        self.right.unwrap_or(SidePose {
            leg: self.leg,
            arm: self.arm,
        })
    }

    /// The full joint targets, clamped to the joint limits.
    pub fn joints(&self) -> Joints<f32> {
        let mut joints = Joints::splat(0.0);
        joints.hip_yaw_pitch = self.hip_yaw_pitch;
        joints.head_pitch = self.head_pitch;
        let right = self.right_side();
        let right_leg = Leg {
            hip_roll: -right.leg.hip_roll,
            ankle_roll: -right.leg.ankle_roll,
            ..right.leg
        };
        joints.legs = LegJoints {
            left: self.leg,
            right: right_leg,
        };
        joints.left_arm = self.arm;
        joints.right_arm = nao::poses::mirror_arm(right.arm);
        let limits = &nao::joint_limits::JOINT_LIMITS;
        joints.zip_with(joints, |joint, value, _| limits.get(joint).clamp(value))
    }
}

/// Stiffness during one phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PhaseStiffness {
    /// HipYawPitch and both legs, 0..1.
    pub legs: f32,
    /// Both arms, 0..1.
    pub arms: f32,
}

impl PhaseStiffness {
    /// Every joint's stiffness (the head at half the arms', it only has to hold itself).
    pub fn joints(&self) -> Joints<f32> {
        let mut stiffness = Joints::splat(self.arms);
        stiffness.head_yaw = 0.5 * self.arms;
        stiffness.head_pitch = 0.5 * self.arms;
        stiffness.hip_yaw_pitch = self.legs;
        stiffness.legs = LegJoints::splat(self.legs);
        stiffness
    }
}

/// One phase of a motion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Keyframe {
    /// What the phase is for, for the operator's messages ("arms under the shoulders").
    pub name: &'static str,
    /// Where the phase ends.
    pub pose: KeyPose,
    /// How long it takes from the previous keyframe's pose (from the measured pose for the first).
    pub duration: Duration,
    /// Stiffness during the phase.
    pub stiffness: PhaseStiffness,
    /// The largest torso tilt from vertical allowed when the phase ends, rad; `None`: not checked.
    pub max_tilt: Option<f32>,
    /// The IMU torso pitch this phase ends at, rad, if the phase is balanced: during it the hips and
    /// ankles get [`BalanceGains`] feedback on the pitch's error against a reference that moves (with the
    /// same smoothstep as the joints) from the previous keyframe's pitch, or the pitch measured when the
    /// phase began if that one has none, to this. `None`: open loop.
    pub torso_pitch: Option<f32>,
    /// A checkpoint on which side the robot lies when the phase ends ([`lying_side`] from the IMU), for
    /// a motion that turns the robot over before it gets up (the back's roll onto the front); `None`:
    /// not checked.
    pub lying: Option<LyingSide>,
}

/// The balance feedback of the phases that carry a [`Keyframe::torso_pitch`]: a PD term on the IMU's
/// torso pitch, as SPL teams balance their get-ups. A torso pitched further forward than the reference
/// extends the hips (HipPitch up) and presses the toes down (AnklePitch up), which moves the centre of
/// mass back over the feet; a torso behind it does the opposite.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BalanceGains {
    /// HipPitch added per radian of pitch error, rad/rad.
    pub hip: f32,
    /// AnklePitch added per radian of pitch error, rad/rad.
    pub ankle: f32,
    /// The pitch rate's weight against the error (the derivative time), s.
    pub rate: f32,
    /// The largest correction of either joint, rad.
    pub limit: f32,
}

impl Default for BalanceGains {
    fn default() -> Self {
        BalanceGains {
            hip: 0.8,
            ankle: 0.4,
            rate: 0.1,
            limit: 0.35,
        }
    }
}

impl BalanceGains {
    /// The HipPitch and AnklePitch corrections for a pitch `error` (measured minus reference, rad) and
    /// the pitch `rate` (rad/s); non-finite readings give none.
    pub fn correction(&self, error: f32, rate: f32) -> (f32, f32) {
        let signal = error + self.rate * rate;
        if !signal.is_finite() {
            return (0.0, 0.0);
        }
        let limit = self.limit.abs();
        (
            (self.hip * signal).clamp(-limit, limit),
            (self.ankle * signal).clamp(-limit, limit),
        )
    }
}

/// The get-up's tuning: the two motions and the conditions to start one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GetUpConfig {
    /// The motion from lying on the front.
    pub front: &'static [Keyframe],
    /// The motion from lying on the back.
    pub back: &'static [Keyframe],
    /// |IMU pitch| beyond which the robot lies on its front (positive) or back (negative), rad.
    pub lying_pitch: f32,
    /// Angular rate (the gyroscope's magnitude) below which the robot counts as still, rad/s.
    pub still_rate: f32,
    /// How long it must have been still before a get-up starts.
    pub still_time: Duration,
    /// A tilt from vertical beyond this at any time during a motion aborts it (the robot rolled past
    /// lying), rad.
    pub abort_tilt: f32,
    /// The balance feedback of the phases that carry a torso pitch.
    pub balance: BalanceGains,
}

impl Default for GetUpConfig {
    fn default() -> Self {
        GetUpConfig {
            front: FRONT,
            back: BACK,
            lying_pitch: 1.1,
            still_rate: 0.25,
            still_time: Duration::from_millis(500),
            abort_tilt: 2.0,
            balance: BalanceGains::default(),
        }
    }
}

impl GetUpConfig {
    /// The motion for `side`.
    pub fn motion(&self, side: LyingSide) -> &'static [Keyframe] {
        match side {
            LyingSide::Front => self.front,
            LyingSide::Back => self.back,
        }
    }
}

/// The torso's tilt from vertical from the IMU's angles, rad: the angle whose cosine is
/// cos(roll)·cos(pitch). Lying, the roll angle is ill-defined (gravity along the torso's x axis), and this
/// form does not depend on it there. Non-finite angles read as upright.
pub fn torso_tilt(imu: &Imu) -> f32 {
    let finite = |value: f32| if value.is_finite() { value } else { 0.0 };
    let cosine = finite(imu.angles.roll).cos() * finite(imu.angles.pitch).cos();
    cosine.clamp(-1.0, 1.0).acos()
}

/// Which side the IMU says the robot lies on, or `None` (upright, or on a side).
///
/// It reads the sine of the pitch, the share of gravity along the torso's forward axis, rather than the
/// pitch itself: a torso turned over can read its attitude either as (roll, pitch) or as (roll ± π,
/// π − pitch), both the same orientation (the IMU's roll wraps at ±π, and its fused pitch can pass a
/// quarter turn after a roll), and the sine is the same for both.
pub fn lying_side(imu: &Imu, config: &GetUpConfig) -> Option<LyingSide> {
    let pitch = imu.angles.pitch;
    let forward = pitch.sin();
    let threshold = config.lying_pitch.clamp(0.0, std::f32::consts::FRAC_PI_2).sin();
    if !forward.is_finite() {
        None
    } else if forward > threshold {
        Some(LyingSide::Front)
    } else if forward < -threshold {
        Some(LyingSide::Back)
    } else {
        None
    }
}

/// How long the robot has lain still, from the gyroscope.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StillWatch {
    since: Option<Duration>,
    rate: f32,
}

impl StillWatch {
    /// Take this cycle's gyroscope reading.
    pub fn update(&mut self, now: Duration, imu: &Imu, config: &GetUpConfig) {
        let g = imu.gyroscope;
        let rate = (g.x * g.x + g.y * g.y + g.z * g.z).sqrt();
        self.rate = if rate.is_finite() { rate } else { f32::INFINITY };
        if self.rate < config.still_rate {
            self.since.get_or_insert(now);
        } else {
            self.since = None;
        }
    }

    /// How long it has been still at `now` (zero while moving).
    pub fn still_for(&self, now: Duration) -> Duration {
        self.since
            .map_or(Duration::ZERO, |since| now.saturating_sub(since))
    }

    /// The latest angular rate, rad/s.
    pub fn rate(&self) -> f32 {
        self.rate
    }
}

/// What a get-up did this cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GetUpStep {
    /// Still moving: request [`GetUp::actuation`].
    Running,
    /// The torso did not follow: stop and relax.
    Failed(GetUpFailure),
    /// Every keyframe reached and checked: the robot crouches upright, ready for the stand.
    Done,
}

/// Why a get-up stopped on its own.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GetUpFailure {
    /// The phase whose checkpoint failed.
    pub phase: &'static str,
    /// The tilt the IMU read, rad.
    pub tilt: f32,
    /// The largest tilt allowed there, rad.
    pub limit: f32,
    /// The side the robot should have lain on there, if that was the checkpoint that failed
    /// ([`Keyframe::lying`]).
    pub expected_side: Option<LyingSide>,
    /// The IMU pitch read there, rad.
    pub pitch: f32,
}

impl std::fmt::Display for GetUpFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if let Some(side) = self.expected_side {
            let side = match side {
                LyingSide::Front => "front",
                LyingSide::Back => "back",
            };
            return write!(
                f,
                "the robot did not turn onto its {side} at \"{}\": IMU pitch {:.0}°, tilt {:.0}°",
                self.phase,
                self.pitch.to_degrees(),
                self.tilt.to_degrees()
            );
        }
        write!(
            f,
            "the torso did not follow the get-up at \"{}\": tilt {:.0}° where at most {:.0}° was expected",
            self.phase,
            self.tilt.to_degrees(),
            self.limit.to_degrees()
        )
    }
}

/// A get-up in progress.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GetUp {
    side: LyingSide,
    motion: &'static [Keyframe],
    /// The keyframe being moved to.
    index: usize,
    /// When that phase started.
    phase_started: Duration,
    /// Where that phase started.
    from: Joints<f32>,
    /// The torso pitch reference when that phase started, rad (see [`Keyframe::torso_pitch`]); `None`
    /// until the first cycle has read the IMU.
    pitch_from: Option<f32>,
    /// This cycle's request.
    actuation: Actuation,
}

impl GetUp {
    /// Start `motion` for `side` at `now` from the `measured` joint angles.
    pub fn start(side: LyingSide, motion: &'static [Keyframe], now: Duration, measured: Joints<f32>) -> Self {
        GetUp {
            side,
            motion,
            index: 0,
            phase_started: now,
            from: measured,
            pitch_from: None,
            actuation: Actuation {
                position: measured,
                stiffness: motion
                    .first()
                    .map_or(Joints::splat(0.0), |frame| frame.stiffness.joints()),
            },
        }
    }

    /// Which side it lies on: the side it started from, or the side a [`Keyframe::lying`] checkpoint
    /// has since confirmed.
    pub fn side(&self) -> LyingSide {
        self.side
    }

    /// The phase being run, if any is left.
    pub fn phase(&self) -> Option<&'static str> {
        self.motion.get(self.index).map(|frame| frame.name)
    }

    /// This cycle's joint targets and stiffness.
    pub fn actuation(&self) -> Actuation {
        self.actuation
    }

    /// Advance to `now` with this cycle's IMU reading.
    pub fn step(&mut self, now: Duration, imu: &Imu, config: &GetUpConfig) -> GetUpStep {
        let tilt = torso_tilt(imu);
        // While the robot turns over (a lying checkpoint is still ahead), it rolls on the ground through
        // head-down attitudes that would read as having rolled past lying; the checkpoint judges the
        // roll instead.
        let turning = self
            .motion
            .get(self.index..)
            .is_some_and(|rest| rest.iter().any(|frame| frame.lying.is_some()));
        if tilt > config.abort_tilt && !turning {
            return GetUpStep::Failed(GetUpFailure {
                phase: self.phase().unwrap_or("the end"),
                tilt,
                limit: config.abort_tilt,
                expected_side: None,
                pitch: imu.angles.pitch,
            });
        }
        let pitch = if imu.angles.pitch.is_finite() {
            imu.angles.pitch
        } else {
            0.0
        };
        self.pitch_from.get_or_insert(pitch);
        loop {
            let pitch_from = self.pitch_from.unwrap_or(pitch);
            let Some(frame) = self.motion.get(self.index) else {
                return GetUpStep::Done;
            };
            let elapsed = now.saturating_sub(self.phase_started);
            let target = frame.pose.joints();
            if elapsed < frame.duration {
                let fraction = elapsed.as_secs_f32() / frame.duration.as_secs_f32().max(f32::EPSILON);
                let eased = fraction * fraction * (3.0 - 2.0 * fraction);
                let mut position = self
                    .from
                    .zip_with(target, |_, from, to| from + (to - from) * eased);
                if let Some(end) = frame.torso_pitch {
                    let reference = pitch_from + (end - pitch_from) * eased;
                    balance(&mut position, &config.balance, pitch - reference, imu.gyroscope.y);
                }
                self.actuation = Actuation {
                    position,
                    stiffness: frame.stiffness.joints(),
                };
                return GetUpStep::Running;
            }
            // The phase is over: hold its pose and check the torso before the next one.
            let mut position = target;
            if let Some(end) = frame.torso_pitch {
                balance(&mut position, &config.balance, pitch - end, imu.gyroscope.y);
            }
            self.actuation = Actuation {
                position,
                stiffness: frame.stiffness.joints(),
            };
            if let Some(limit) = frame.max_tilt
                && tilt > limit
            {
                return GetUpStep::Failed(GetUpFailure {
                    phase: frame.name,
                    tilt,
                    limit,
                    expected_side: None,
                    pitch,
                });
            }
            if let Some(expected) = frame.lying {
                if lying_side(imu, config) != Some(expected) {
                    return GetUpStep::Failed(GetUpFailure {
                        phase: frame.name,
                        tilt,
                        limit: config.abort_tilt,
                        expected_side: Some(expected),
                        pitch,
                    });
                }
                // Turned over: from here on the robot lies on this side (what an interruption's
                // protective hold is chosen for).
                self.side = expected;
            }
            self.index += 1;
            self.phase_started += frame.duration;
            self.from = target;
            self.pitch_from = Some(frame.torso_pitch.unwrap_or(pitch));
        }
    }
}

/// Add the balance correction for a pitch `error` and `rate` to both legs' HipPitch and AnklePitch,
/// within the joint limits.
fn balance(position: &mut Joints<f32>, gains: &BalanceGains, error: f32, rate: f32) {
    let (hip, ankle) = gains.correction(error, rate);
    let limits = &nao::joint_limits::JOINT_LIMITS.legs;
    for (leg, limit) in [
        (&mut position.legs.left, &limits.left),
        (&mut position.legs.right, &limits.right),
    ] {
        leg.hip_pitch = limit.hip_pitch.clamp(leg.hip_pitch + hip);
        leg.ankle_pitch = limit.ankle_pitch.clamp(leg.ankle_pitch + ankle);
    }
}

#[cfg(test)]
mod tests;
