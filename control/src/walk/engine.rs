//! The walk engine the agent's executor steps once per body cycle: it holds the active walk program (stand,
//! gait, playback or sit), advances its clock by the cycle's `dt`, applies requested gait switches at the
//! next period boundary, and blends every transition so that no joint jumps.
//!
//! A gait is steered ([`super::steering`]): [`WalkEngine::set_request`] sets the walk request (a body
//! velocity; `None` walks the gait's own straight cruise) and [`WalkEngine::set_turn_correction`] the turn
//! the robot's heading hold adds; both take effect at the next step boundary. Playback ignores them: a
//! recorded cycle walks straight.
//!
//! `step` never fails and never allocates: programs are validated when they are set, and if a gait instant
//! were ever unreachable the engine holds its last output instead.

use std::time::Duration;

use protocol::{
    GaitParameters, GaitTag, LegJoints, ProgramKind, WalkCycle, WalkPhase, WalkProgram, WalkVelocity,
};

use super::blend::{Blend, largest, smoothstep};
use super::playback::{CycleError, cycle_duration, sample_cycle, validate_cycle};
use super::steering::{Steering, joints_of};
use crate::gait::trajectory::swing_at;
use crate::gait::{GaitError, NAO_LEG, default_parameters, phase_at, standing_joints, validate};

/// Shortest transition between programs, seconds.
pub const MINIMUM_BLEND: f64 = 0.3;
/// Average joint speed while sitting down, rad/s: slow, because the robot may be tired or falling.
pub const SIT_RATE: f64 = 0.5;
/// Shortest sit-down, seconds.
pub const MINIMUM_SIT: f64 = 1.0;

/// Why a program or a switch was refused. The engine keeps running its current program.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WalkError {
    /// The gait parameters cannot be executed.
    #[error("gait {tag:?} refused: {source}")]
    InvalidGait {
        /// The database entry.
        tag: GaitTag,
        /// Why.
        source: GaitError,
    },
    /// The walk cycle cannot be played.
    #[error("playback refused: {0}")]
    InvalidCycle(#[from] CycleError),
    /// A gait switch needs a running gait.
    #[error("gait switch to {tag:?} refused: the running program is {program:?}, not a gait")]
    NotWalking {
        /// The gait asked for.
        tag: GaitTag,
        /// What is running.
        program: ProgramKind,
    },
}

/// What the engine commands for one body cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WalkOutput {
    /// The 10 leg joints, rad.
    pub legs: LegJoints<f64>,
    /// The shared HipYawPitch joint, rad: how the feet turn (0 for a straight gait, stand, sit, playback).
    pub hip_yaw_pitch: f64,
    /// The velocity the gait's current step executes (the request after the acceleration limit, without
    /// the heading hold's correction); `None` unless a gait runs.
    pub velocity: Option<WalkVelocity>,
    /// Where the walk is, for gait and playback programs.
    pub phase: Option<WalkPhase>,
    /// The gait a requested switch went to during this cycle.
    pub switched_to: Option<GaitTag>,
    /// The running program.
    pub program: ProgramKind,
}

#[derive(Debug, Clone, PartialEq)]
enum Active {
    Stand,
    Gait {
        tag: GaitTag,
        parameters: GaitParameters,
        steering: Steering,
    },
    Playback(WalkCycle),
    Sit {
        from: LegJoints<f64>,
        duration: f64,
    },
}

/// Executes walk programs one body cycle at a time.
#[derive(Debug, Clone, PartialEq)]
pub struct WalkEngine {
    active: Active,
    /// Seconds into the current period (gait, playback) or since the program started (stand, sit).
    time: f64,
    /// Completed periods since the program started.
    cycle: u64,
    blend: Blend,
    last: LegJoints<f64>,
    last_hip_yaw_pitch: f64,
    pending: Option<(GaitTag, GaitParameters)>,
    request: Option<WalkVelocity>,
    turn_correction: f64,
}

impl Default for WalkEngine {
    fn default() -> Self {
        Self::new()
    }
}

impl WalkEngine {
    /// A standing engine.
    pub fn new() -> Self {
        WalkEngine {
            active: Active::Stand,
            time: 0.0,
            cycle: 0,
            blend: Blend::none(),
            last: Self::stand_pose(),
            last_hip_yaw_pitch: 0.0,
            pending: None,
            request: None,
            turn_correction: 0.0,
        }
    }

    /// The stand pose: the default gait's posture with the feet side by side.
    pub fn stand_pose() -> LegJoints<f64> {
        // The default parameters are validated by a test, so the straight-leg fallback is never used.
        standing_joints(&default_parameters(), &NAO_LEG).unwrap_or(LegJoints::splat(0.0))
    }

    /// The sit pose: a deep crouch with flat feet (hip + knee + ankle pitch = 0), within the joint limits.
    pub fn sit_pose() -> LegJoints<f64> {
        nao::poses::both_legs(nao::poses::WALK_SIT_LEG)
    }

    /// The kind of program running.
    pub fn program_kind(&self) -> ProgramKind {
        match self.active {
            Active::Stand => ProgramKind::Stand,
            Active::Gait { .. } => ProgramKind::Gait,
            Active::Playback(_) => ProgramKind::Playback,
            Active::Sit { .. } => ProgramKind::Sit,
        }
    }

    /// The running gait's tag and parameters, if a gait runs.
    pub fn gait(&self) -> Option<(GaitTag, GaitParameters)> {
        match self.active {
            Active::Gait { tag, parameters, .. } => Some((tag, parameters)),
            _ => None,
        }
    }

    /// The last commanded leg joints.
    pub fn last_output(&self) -> LegJoints<f64> {
        self.last
    }

    /// The walk request from now on (clamped to [`protocol::WALK_VELOCITY_LIMITS`]); `None` walks the gait's
    /// own straight cruise. A running gait takes it at its next step boundary.
    pub fn set_request(&mut self, request: Option<WalkVelocity>) {
        self.request = request.filter(WalkVelocity::is_finite);
        if let Active::Gait { steering, .. } = &mut self.active {
            steering.set_request(self.request);
        }
    }

    /// The turn (rad/s) the robot's heading hold adds to the next steps, bounded by
    /// [`super::steering::MAXIMUM_TURN_CORRECTION`].
    pub fn set_turn_correction(&mut self, turn: f64) {
        self.turn_correction = if turn.is_finite() { turn } else { 0.0 };
        if let Active::Gait { steering, .. } = &mut self.active {
            steering.set_turn_correction(self.turn_correction);
        }
    }

    /// The velocity the running gait's current step executes, before the turn correction.
    pub fn executed_velocity(&self) -> Option<WalkVelocity> {
        match &self.active {
            Active::Gait { steering, .. } => Some(steering.executed()),
            _ => None,
        }
    }

    fn steering_for(&self, parameters: &GaitParameters, time: f64) -> Steering {
        match &self.active {
            // Changing a running gait keeps the feet where they are and the velocity reached.
            Active::Gait { steering, .. } => Steering::continued(steering),
            _ => Steering::start(parameters, &NAO_LEG, time, self.request, self.turn_correction),
        }
    }

    /// Start `program` now, blended from the current pose. A refused program leaves the engine unchanged.
    pub fn set_program(&mut self, program: WalkProgram) -> Result<(), WalkError> {
        match program {
            WalkProgram::Stand => {
                self.start(Active::Stand, 0.0);
            }
            WalkProgram::Gait { tag, parameters } => {
                validate(&parameters, &NAO_LEG).map_err(|source| WalkError::InvalidGait { tag, source })?;
                // Changing a running gait keeps its place in the period, so the feet keep their rhythm.
                let time = match self.active {
                    Active::Gait { parameters: old, .. } => {
                        self.time / old.period_seconds() * parameters.period_seconds()
                    }
                    _ => 0.0,
                };
                let steering = self.steering_for(&parameters, time);
                self.start(
                    Active::Gait {
                        tag,
                        parameters,
                        steering,
                    },
                    time,
                );
            }
            WalkProgram::Playback(cycle) => {
                validate_cycle(&cycle)?;
                self.start(Active::Playback(cycle), 0.0);
            }
            WalkProgram::Sit => {
                let from = self.last;
                let distance = largest(&Self::sit_pose().zip_with(from, |sit, now| sit - now));
                let duration = MINIMUM_SIT.max(distance / SIT_RATE);
                self.active = Active::Sit { from, duration };
                self.time = 0.0;
                self.cycle = 0;
                // HipYawPitch goes back to 0 over the blend; the legs follow the sit's own interpolation.
                self.blend = Blend::with_hip(LegJoints::splat(0.0), self.last_hip_yaw_pitch, MINIMUM_BLEND);
                self.pending = None;
            }
        }
        Ok(())
    }

    fn start(&mut self, active: Active, time: f64) {
        let restarting = !matches!(
            (&self.active, &active),
            (Active::Gait { .. }, Active::Gait { .. })
        );
        self.active = active;
        self.time = time;
        if restarting {
            self.cycle = 0;
        }
        self.pending = None;
        let (target, hip_yaw_pitch) = self.target();
        let offset = self.last.zip_with(target, |now, target| now - target);
        self.blend = Blend::with_hip(offset, self.last_hip_yaw_pitch - hip_yaw_pitch, MINIMUM_BLEND);
    }

    /// Switch to another gait at the next period boundary. Needs a running gait; a second request before
    /// the boundary replaces the first.
    pub fn request_gait_switch(&mut self, tag: GaitTag, parameters: GaitParameters) -> Result<(), WalkError> {
        if !matches!(self.active, Active::Gait { .. }) {
            return Err(WalkError::NotWalking {
                tag,
                program: self.program_kind(),
            });
        }
        validate(&parameters, &NAO_LEG).map_err(|source| WalkError::InvalidGait { tag, source })?;
        self.pending = Some((tag, parameters));
        Ok(())
    }

    /// The active program's own pose at the current time, before blending: the leg joints and HipYawPitch.
    fn target(&self) -> (LegJoints<f64>, f64) {
        match &self.active {
            Active::Stand => (Self::stand_pose(), 0.0),
            Active::Gait {
                parameters, steering, ..
            } => {
                let u = swing_at(parameters, self.time).1;
                joints_of(parameters, &NAO_LEG, steering.half(), u)
                    .map_or((self.last, self.last_hip_yaw_pitch), |(hip, legs)| (legs, hip))
            }
            Active::Playback(cycle) => (sample_cycle(cycle, self.time), 0.0),
            Active::Sit { from, duration } => {
                let weight = smoothstep(self.time / duration);
                (
                    from.zip_with(Self::sit_pose(), |start, end| start + weight * (end - start)),
                    0.0,
                )
            }
        }
    }

    fn period(&self) -> Option<(f64, u16)> {
        match &self.active {
            Active::Gait { parameters, .. } => Some((parameters.period_seconds(), parameters.phase_count)),
            Active::Playback(cycle) => Some((cycle_duration(cycle), cycle.phase_count)),
            Active::Stand | Active::Sit { .. } => None,
        }
    }

    /// Advance by one body cycle of length `dt` and return the command for it.
    pub fn step(&mut self, dt: Duration) -> WalkOutput {
        let seconds = dt.as_secs_f64();
        self.time += seconds;
        let mut crossed_boundary = false;
        if let Some((period, _)) = self.period() {
            if self.time >= period {
                let completed = (self.time / period).floor();
                self.time -= completed * period;
                self.cycle = self.cycle.saturating_add(completed as u64);
                crossed_boundary = true;
            }
        } else if let Active::Sit { duration, .. } = self.active {
            self.time = self.time.min(duration);
        }
        self.blend.advance(seconds);
        let mut switched_to = None;
        if crossed_boundary
            && let Some((tag, parameters)) = self.pending.take()
            && let Active::Gait { steering, .. } = self.active
        {
            let old_period = self.period().map_or(1.0, |(period, _)| period);
            self.active = Active::Gait {
                tag,
                parameters,
                steering: Steering::continued(&steering),
            };
            self.time =
                (self.time / old_period * parameters.period_seconds()).min(parameters.period_seconds());
            switched_to = Some(tag);
        }
        let time = self.time;
        if let Active::Gait {
            parameters, steering, ..
        } = &mut self.active
        {
            steering.at_boundary(parameters, &NAO_LEG, time);
        }
        let (target, target_hip) = self.target();
        if switched_to.is_some() {
            // The new parameters start from the last output, blended like any program change.
            let offset = self.last.zip_with(target, |now, target| now - target);
            self.blend = Blend::with_hip(offset, self.last_hip_yaw_pitch - target_hip, MINIMUM_BLEND);
        }
        let legs = self.blend.apply(target);
        let hip_yaw_pitch = self.blend.apply_hip(target_hip);
        self.last = legs;
        self.last_hip_yaw_pitch = hip_yaw_pitch;
        WalkOutput {
            legs,
            hip_yaw_pitch,
            velocity: self.executed_velocity(),
            phase: self
                .period()
                .map(|(period, phase_count)| phase_at(self.cycle, self.time / period, phase_count)),
            switched_to,
            program: self.program_kind(),
        }
    }
}
