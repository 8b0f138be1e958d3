//! The real-time executor, run once per body cycle: walk program, corrections, limits, actuation.
//!
//! It is pure and clock-free: time is the `now` argument (the robot's clock since the agent started), the
//! sensors are an argument, and the network reaches it only through [`Executor::handle_message`] and
//! [`Executor::handle_datagram`]. The same executor therefore runs behind the QUIC server, against LoLA, and
//! in the station's lockstep loop on a virtual clock. Every cycle returns an actuation, whatever happened:
//! missing or bad data degrades to holding a safe pose.
//!
//! The walk programs `Gait` and `Playback` run `control::walk::WalkEngine`, whose phase goes into every
//! frame; gait switches take effect at its next cycle boundary. While one runs, the balance stabiliser
//! (`control::walk::balance`, [`ExecutorConfig::balance`]) adds its feedback from the IMU to the legs.

pub mod correction;
pub mod fall;
mod getting_up;
pub mod getup;
mod handover;
pub mod leds;
pub mod placement;
pub mod poses;
mod protection;
pub use getting_up::LYING_PROGRAM_REFUSAL;
pub use handover::ObserverRequest;
pub mod session;
pub mod validate;
pub mod walk_request;

use std::time::Duration;

use crate::limits::{ActuationLimiter, LimitOutcome, LimiterConfig};
use protocol::{
    Actuation, AgentDatagram, AgentEvent, AgentMessage, AgentState, ArmState, BodySensors, Command,
    CommandEnvelope, CorrectionPolicy, FootPlacement, GaitTag, Hello, HipCorrection, JointTargets, Joints,
    NackReason, ProgramKind, Reply, SensorFrame, StationDatagram, StationMessage, WalkProgram, WatchdogState,
};

use control::smoothing::ImuSmoother;
use control::walk::{BalanceConfig, Balancer, FootPlacer, WalkEngine, WalkOutput};

use crate::heading::HeadingHold;
use crate::health::{Health, HealthConfig};
use crate::watchdog::{Activity, Watchdog, WatchdogConfig};
use correction::{CorrectionIssue, LiveCorrection};
use placement::{LivePlacement, PlacementIssue};
use poses::{PoseTransition, active_stiffness, sit_pose, stand_pose};
use session::Session;
use walk_request::{LiveWalkRequest, WalkRequestIssue};

/// Torso tilt beyond which the robot is certainly lying, rad (about 57°): the fall rule before fall
/// protection ([`fall::FallConfig::legacy`]).
pub const FALL_TILT: f32 = 1.0;

/// Why `Arm` is refused while a fall is still under way (a lying robot may be armed, for `GetUp` only).
pub const FALLEN_ARM_REFUSAL: &str =
    "the robot is still falling or settling: wait until it lies still, then arm";

/// Why a walk is refused after a fall until the re-armed robot stands.
pub const FALLEN_WALK_REFUSAL: &str = "the robot fell: stand it upright and arm again before walking";

/// How often accumulated limit clamps are reported as an event.
pub const CLAMP_REPORT_INTERVAL: Duration = Duration::from_secs(1);

/// The executor's tuning.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExecutorConfig {
    /// Watchdog timing.
    pub watchdog: WatchdogConfig,
    /// Rate limit.
    pub limiter: LimiterConfig,
    /// How long standing up or a commanded sit takes.
    pub pose_transition: Duration,
    /// Heat and battery thresholds.
    pub health: HealthConfig,
    /// Fall detection and protection.
    pub fall: fall::FallConfig,
    /// The get-up motions and when one may start.
    pub getup: getup::GetUpConfig,
    /// The walk's balance stabiliser (posture and gyroscope feedback on the legs). Off by default: with
    /// it on, "open loop" in the trial and demonstration tables would no longer be open loop, and a
    /// station sending the hand-tuned policy would double its posture gain. `BalanceConfig::default()`
    /// holds the gains tuned on development seeds (docs/experiments/walk-balance.md).
    pub balance: BalanceConfig,
}

impl Default for ExecutorConfig {
    fn default() -> Self {
        ExecutorConfig {
            watchdog: WatchdogConfig::default(),
            limiter: LimiterConfig::default(),
            pose_transition: Duration::from_millis(1500),
            health: HealthConfig::default(),
            fall: fall::FallConfig::default(),
            getup: getup::GetUpConfig::default(),
            balance: BalanceConfig::off(),
        }
    }
}

/// What one body cycle produced.
#[derive(Debug, Clone, PartialEq)]
pub struct CycleOutput {
    /// To write to the body: already limited, always finite.
    pub actuation: Actuation,
    /// To send to the station.
    pub frame: SensorFrame,
    /// To tell the operator (usually empty, which does not allocate).
    pub events: Vec<AgentEvent>,
    /// The status LEDs (see [`leds`]).
    pub leds: protocol::lola::Leds,
}

/// Inputs the executor dropped, for the link statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ExecutorCounters {
    /// Commands refused by the session gate (no handshake, mismatch, replayed identifier).
    pub refused_commands: u64,
    /// Correction datagrams older than the newest one.
    pub stale_corrections: u64,
    /// Correction datagrams that were not finite, or arrived without a handshake.
    pub rejected_corrections: u64,
    /// Actuations rejected by the limiter (the previous one was held).
    pub rejected_actuations: u64,
    /// Commands that arrived after their expiry and were refused.
    pub expired_commands: u64,
}

/// The executor. See the module documentation.
#[derive(Debug)]
pub struct Executor {
    config: ExecutorConfig,
    hello: Hello,
    session: Session,
    arm: ArmState,
    watchdog: Watchdog,
    program: ProgramKind,
    walk_program: Option<WalkProgram>,
    gait: GaitTag,
    pending_gait: Option<GaitTag>,
    transition: Option<PoseTransition>,
    correction: LiveCorrection,
    live_placement: LivePlacement,
    walk_request: LiveWalkRequest,
    heading: HeadingHold,
    policy: Option<CorrectionPolicy>,
    limiter: Option<ActuationLimiter>,
    sequence: u64,
    fall_detected: bool,
    fall: fall::FallProtection,
    pending_events: Vec<AgentEvent>,
    unreported_clamps: u32,
    last_clamp_report: Duration,
    total_clamps: u32,
    counters: ExecutorCounters,
    walk: WalkEngine,
    walk_output: Option<WalkOutput>,
    /// Moves the swing foot's landing point for a policy's foot placement (issue 24).
    placer: FootPlacer,
    /// The balance stabiliser's filters, and what it adds to the walk's legs this cycle.
    balancer: Balancer,
    balance_offsets: protocol::LegJoints<f64>,
    last_cycle: Option<Duration>,
    imu_smoother: ImuSmoother,
    smoothed_imu: protocol::Imu,
    ever_connected: bool,
    shutting_down: bool,
    health: Health,
    relax_when_seated: bool,
    /// The get-up in progress ([`getup`]).
    getup: Option<getup::GetUp>,
    /// How long the robot has been still, for `GetUp`.
    still: getup::StillWatch,
    /// The latest IMU reading, for choosing a get-up when the command arrives.
    last_imu: protocol::Imu,
    /// The latest measured joint angles, where a get-up starts from.
    last_measured: Joints<f32>,
}

impl Executor {
    /// A disarmed, relaxed executor whose clock starts at zero.
    pub fn new(config: ExecutorConfig) -> Self {
        Executor {
            config,
            hello: session::agent_hello(),
            session: Session::default(),
            arm: ArmState::Disarmed,
            watchdog: Watchdog::new(config.watchdog, Duration::ZERO),
            program: ProgramKind::Relaxed,
            walk_program: None,
            gait: GaitTag::None,
            pending_gait: None,
            transition: None,
            correction: LiveCorrection::default(),
            live_placement: LivePlacement::default(),
            walk_request: LiveWalkRequest::default(),
            heading: HeadingHold::default(),
            policy: None,
            limiter: None,
            sequence: 0,
            fall_detected: false,
            fall: fall::FallProtection::default(),
            pending_events: Vec::new(),
            unreported_clamps: 0,
            last_clamp_report: Duration::ZERO,
            total_clamps: 0,
            counters: ExecutorCounters::default(),
            walk: WalkEngine::new(),
            walk_output: None,
            placer: FootPlacer::default(),
            balancer: Balancer::default(),
            balance_offsets: protocol::LegJoints::default(),
            imu_smoother: ImuSmoother::default(),
            smoothed_imu: protocol::Imu::default(),
            last_cycle: None,
            ever_connected: false,
            shutting_down: false,
            health: Health::new(config.health),
            relax_when_seated: false,
            getup: None,
            still: getup::StillWatch::default(),
            last_imu: protocol::Imu::default(),
            last_measured: stand_pose(),
        }
    }

    /// The agent is stopping (SIGTERM or SIGINT): disarm, sit down over the watchdog's sit time and relax.
    /// From now on every command but the stopping ones is refused.
    pub fn begin_shutdown(&mut self, now: Duration) {
        self.shutting_down = true;
        if self.arm == ArmState::Armed {
            self.arm = ArmState::Disarmed;
        }
        // A half-risen robot cannot sit: it goes down softly and relaxes.
        self.interrupt_getup(now, "the agent is stopping");
        if self.program != ProgramKind::Relaxed {
            self.begin_pose(now, ProgramKind::Sit);
            if let Some(transition) = &mut self.transition {
                transition.duration = self.config.watchdog.sit_duration;
            }
        }
    }

    /// Whether a shutdown has ended with the robot seated and relaxed.
    pub fn shutdown_complete(&self) -> bool {
        self.shutting_down && self.program == ProgramKind::Relaxed
    }

    /// Relax at once (a second stop signal): stiffness 0 from the next cycle, whatever the pose.
    pub fn relax_now(&mut self) {
        self.shutting_down = true;
        if self.arm == ArmState::Armed {
            self.arm = ArmState::Disarmed;
        }
        self.program = ProgramKind::Relaxed;
        self.transition = None;
        self.getup = None;
    }

    /// The body was away (LoLA restarted, reconnected or stalled): the joints may have gone limp or moved,
    /// so the next cycle's rate limit starts again from the measured pose and stiffness, and stiffness
    /// rises at the limiter's ramp rather than jumping back to the old targets.
    pub fn resume_from_measured(&mut self) {
        self.limiter = None;
    }

    /// How the station link looks from the robot at `now`, for the ear LEDs.
    pub fn link_health(&self, now: Duration) -> leds::LinkHealth {
        if !self.ever_connected {
            leds::LinkHealth::NeverConnected
        } else if now.saturating_sub(self.watchdog.last_heartbeat()) <= leds::FRESH_HEARTBEAT {
            leds::LinkHealth::Fresh
        } else {
            leds::LinkHealth::Stale
        }
    }

    /// A new station connection begins: the handshake and the identifier and sequence counters start over.
    /// The robot's state (arm, program, watchdog) is kept: a reconnect never re-arms.
    pub fn connection_opened(&mut self) {
        self.counters.refused_commands += self.session.refused();
        self.session = Session::default();
        self.correction.reset();
        self.live_placement.reset();
        self.walk_request.reset();
    }

    /// The robot's heading estimate and hold (gyroscope only).
    pub fn heading(&self) -> &HeadingHold {
        &self.heading
    }

    /// The agent's own `Hello`, sent first on every connection.
    pub fn hello(&self) -> &Hello {
        &self.hello
    }

    /// The handshake state of the current connection.
    pub fn handshake(&self) -> &session::Handshake {
        self.session.handshake()
    }

    /// Dropped-input counters.
    pub fn counters(&self) -> ExecutorCounters {
        ExecutorCounters {
            refused_commands: self.counters.refused_commands + self.session.refused(),
            ..self.counters
        }
    }

    /// Fall protection's state: the phase and, during a fall, its direction.
    pub fn fall(&self) -> &fall::FallProtection {
        &self.fall
    }

    /// The agent state as the next frame will report it.
    pub fn state(&self) -> AgentState {
        AgentState {
            arm: self.arm,
            program: self.program,
            watchdog: self.watchdog.state(),
            fall_detected: self.fall_detected,
            gait: self.gait,
            // Policies are evaluated on the agent (control::policy::evaluate) while walking.
            policy_active: self
                .policy
                .as_ref()
                .is_some_and(|policy| *policy != CorrectionPolicy::OpenLoop),
            clamp_count: self.total_clamps,
            heat: self.health.hottest().1,
            battery: self.health.battery(),
        }
    }

    /// A message from the reliable stream, at `now`. Returns the one message to answer with.
    pub fn handle_message(&mut self, now: Duration, message: StationMessage) -> AgentMessage {
        match message {
            StationMessage::Hello(theirs) => {
                self.session.hello(&self.hello, &theirs);
                self.ever_connected |= self.session.agreed();
                AgentMessage::Hello(self.hello.clone())
            }
            StationMessage::Command(envelope) => AgentMessage::Reply(self.handle_command(now, envelope)),
        }
    }

    fn handle_command(&mut self, now: Duration, envelope: CommandEnvelope) -> Reply {
        let id = envelope.id;
        let verdict = self
            .session
            .admit(id)
            .and_then(|()| refuse_if_expired(now, &envelope))
            .and_then(|()| self.execute(now, envelope.command));
        if matches!(verdict, Err(NackReason::Expired { .. })) {
            self.counters.expired_commands += 1;
        }
        match verdict {
            Ok(()) => Reply::Ack { id },
            Err(reason) => Reply::Nack { id, reason },
        }
    }

    fn execute(&mut self, now: Duration, command: Command) -> Result<(), NackReason> {
        let latched = self.arm == ArmState::EmergencyStopped;
        if self.shutting_down && !matches!(command, Command::EmergencyStop | Command::Disarm) {
            return Err(NackReason::Invalid(
                "the agent is stopping: the robot sits down and relaxes".to_owned(),
            ));
        }
        match command {
            Command::Arm if latched => Err(NackReason::EmergencyStopLatched),
            Command::Arm => {
                // A critical joint or battery sat the robot down; it stays down while the cause lasts.
                if let Some(reason) = self.health.refuse_arm() {
                    return Err(reason);
                }
                // A robot lying after a fall is armed for getting up only: it stays relaxed, and walks,
                // stands and sits are refused until a `GetUp` has stood it up (docs/agent.md, "Getting
                // up"). Stiffening it into a stand from the ground would hurt it.
                if self.lying_after_fall() {
                    if self.program == ProgramKind::GetUp {
                        return Ok(());
                    }
                    if matches!(
                        self.fall.phase,
                        fall::FallPhase::Falling { .. } | fall::FallPhase::Impact { .. }
                    ) {
                        return Err(NackReason::Invalid(FALLEN_ARM_REFUSAL.to_owned()));
                    }
                    self.relax_when_seated = false;
                    let was_fallback = self.watchdog.in_fallback();
                    self.watchdog.arm(now);
                    if was_fallback {
                        self.pending_events
                            .push(AgentEvent::Watchdog(WatchdogState::Nominal));
                    }
                    self.arm = ArmState::Armed;
                    self.program = ProgramKind::Relaxed;
                    self.transition = None;
                    return Ok(());
                }
                self.relax_when_seated = false;
                let was_fallback = self.watchdog.in_fallback();
                self.watchdog.arm(now);
                self.arm = ArmState::Armed;
                if was_fallback || matches!(self.program, ProgramKind::Relaxed | ProgramKind::Sit) {
                    self.begin_pose(now, ProgramKind::Stand);
                }
                if was_fallback {
                    self.pending_events
                        .push(AgentEvent::Watchdog(WatchdogState::Nominal));
                }
                Ok(())
            }
            Command::Disarm => {
                self.arm = ArmState::Disarmed;
                self.interrupt_getup(now, "disarmed by the operator");
                if self.is_walking() {
                    self.begin_pose(now, ProgramKind::Stand);
                }
                Ok(())
            }
            Command::EmergencyStop => {
                self.emergency_stop(now);
                Ok(())
            }
            Command::Relax if self.is_walking() => Err(NackReason::Invalid(
                "Relax refused while walking: stand or sit first".to_owned(),
            )),
            // A standing robot without stiffness collapses: relaxing is for a seated or lying robot.
            Command::Relax if !self.safe_to_relax(now) => Err(NackReason::Invalid(
                "Relax refused: the robot is standing and would collapse; sit it down first".to_owned(),
            )),
            Command::Relax => {
                self.program = ProgramKind::Relaxed;
                self.transition = None;
                self.getup = None;
                Ok(())
            }
            Command::SetWalkProgram(_) | Command::SwitchGait { .. } if latched => {
                Err(NackReason::EmergencyStopLatched)
            }
            Command::SetWalkProgram(_) | Command::SwitchGait { .. } if self.lying_after_fall() => {
                Err(NackReason::Invalid(LYING_PROGRAM_REFUSAL.to_owned()))
            }
            Command::GetUp => self.start_getup(now),
            Command::SetWalkProgram(program) => self.set_program(now, program),
            Command::SwitchGait { tag, parameters } => {
                self.require_motion()?;
                validate::check_gait(&parameters).map_err(NackReason::Invalid)?;
                if self.program != ProgramKind::Gait {
                    return Err(NackReason::Invalid("SwitchGait needs a running gait".to_owned()));
                }
                self.walk
                    .request_gait_switch(tag, parameters)
                    .map_err(|error| NackReason::Invalid(error.to_string()))?;
                self.walk_program = Some(WalkProgram::Gait { tag, parameters });
                self.pending_gait = Some(tag);
                Ok(())
            }
            Command::UploadPolicy(policy) => {
                control::policy::validate(&policy).map_err(|error| NackReason::Invalid(error.to_string()))?;
                self.policy = Some(policy);
                Ok(())
            }
            // The holder already has control; releasing it is the server's to carry out after the Ack
            // (it owns the seat), through [`Executor::release_control`].
            Command::TakeControl | Command::ReleaseControl => Ok(()),
            // The operator confirmed that the robot may collapse; it is disarmed so nothing resumes.
            Command::ForceRelax => {
                if self.arm == ArmState::Armed {
                    self.arm = ArmState::Disarmed;
                }
                self.program = ProgramKind::Relaxed;
                self.transition = None;
                self.getup = None;
                Ok(())
            }
        }
    }

    /// Seated (a finished sit, or the watchdog's), lying after a fall, or already relaxed.
    fn safe_to_relax(&self, now: Duration) -> bool {
        let seated = self.program == ProgramKind::Sit
            && self
                .transition
                .is_none_or(|transition| transition.progress(now) >= 1.0);
        self.program == ProgramKind::Relaxed
            || seated
            || self.watchdog.state() == WatchdogState::Seated
            || self.fall_detected
    }

    fn refuse_if_unhealthy(&self) -> Result<(), NackReason> {
        self.health.refuse_walk().map_or(Ok(()), Err)
    }

    fn require_motion(&self) -> Result<(), NackReason> {
        if self.arm != ArmState::Armed || self.watchdog.in_fallback() {
            return Err(NackReason::NotArmed);
        }
        // The fall is cleared once the re-armed robot stands upright (`detect_fall`); until then a walk
        // would start from the ground.
        if self.fall_detected {
            return Err(NackReason::Invalid(FALLEN_WALK_REFUSAL.to_owned()));
        }
        Ok(())
    }

    fn set_program(&mut self, now: Duration, program: WalkProgram) -> Result<(), NackReason> {
        validate::check_program(&program).map_err(NackReason::Invalid)?;
        match &program {
            WalkProgram::Stand => self.begin_pose(now, ProgramKind::Stand),
            WalkProgram::Sit => self.begin_pose(now, ProgramKind::Sit),
            WalkProgram::Gait { tag, .. } => {
                self.require_motion()?;
                self.refuse_if_unhealthy()?;
                if self.program != ProgramKind::Gait {
                    self.walk_request.walk_started(now);
                }
                self.walk
                    .set_program(program.clone())
                    .map_err(|error| NackReason::Invalid(error.to_string()))?;
                self.program = ProgramKind::Gait;
                self.gait = *tag;
                self.walk_program = Some(program);
                // Walking counts from the command: the station's setpoints have 0.5 s to start flowing.
                self.watchdog.setpoint(now);
            }
            WalkProgram::Playback(_) => {
                self.require_motion()?;
                self.refuse_if_unhealthy()?;
                self.walk
                    .set_program(program.clone())
                    .map_err(|error| NackReason::Invalid(error.to_string()))?;
                self.program = ProgramKind::Playback;
                self.gait = GaitTag::None;
                self.walk_program = Some(program);
                self.watchdog.setpoint(now);
            }
        }
        Ok(())
    }

    /// A datagram at `now`. Returns the datagram to answer with (a heartbeat echo).
    pub fn handle_datagram(&mut self, now: Duration, datagram: StationDatagram) -> Option<AgentDatagram> {
        match datagram {
            StationDatagram::Heartbeat {
                sequence,
                station_time_ns,
            } => {
                if self.session.agreed() {
                    self.watchdog.heartbeat(now);
                }
                Some(AgentDatagram::HeartbeatEcho {
                    sequence,
                    station_time_ns,
                    robot_time_ns: duration_ns(now),
                })
            }
            StationDatagram::Correction {
                sequence,
                correction,
                valid_for_ms,
            } => {
                if !self.session.agreed() {
                    self.counters.rejected_corrections += 1;
                    return None;
                }
                let valid_for = Duration::from_millis(u64::from(valid_for_ms));
                let (taken, issue) = self.correction.offer(now, sequence, correction, valid_for);
                if taken {
                    self.watchdog.setpoint(now);
                }
                match issue {
                    Some(CorrectionIssue::Stale { .. }) => self.counters.stale_corrections += 1,
                    Some(issue) => {
                        if !taken {
                            self.counters.rejected_corrections += 1;
                        }
                        self.push_event(AgentEvent::CorrectionRejected(issue.to_string()));
                    }
                    None => {}
                }
                None
            }
            StationDatagram::FootPlacement {
                sequence,
                placement,
                valid_for_ms,
            } => {
                if !self.session.agreed() {
                    self.counters.rejected_corrections += 1;
                    return None;
                }
                let valid_for = Duration::from_millis(u64::from(valid_for_ms));
                let (taken, issue) = self.live_placement.offer(now, sequence, placement, valid_for);
                match issue {
                    Some(PlacementIssue::Stale { .. }) => self.counters.stale_corrections += 1,
                    Some(issue) => {
                        if !taken {
                            self.counters.rejected_corrections += 1;
                        }
                        self.push_event(AgentEvent::CorrectionRejected(issue.to_string()));
                    }
                    None => {}
                }
                None
            }
            StationDatagram::WalkVelocity {
                sequence,
                velocity,
                valid_for_ms,
            } => {
                if !self.session.agreed() {
                    self.counters.rejected_corrections += 1;
                    return None;
                }
                let valid_for = Duration::from_millis(u64::from(valid_for_ms));
                let (taken, issue) = self.walk_request.offer(now, sequence, velocity, valid_for);
                if taken {
                    self.watchdog.setpoint(now);
                }
                match issue {
                    Some(WalkRequestIssue::Stale { .. }) => self.counters.stale_corrections += 1,
                    Some(issue) => {
                        if !taken {
                            self.counters.rejected_corrections += 1;
                        }
                        self.push_event(AgentEvent::CorrectionRejected(issue.to_string()));
                    }
                    None => {}
                }
                None
            }
        }
    }

    /// One body cycle at `now` with the sensors just read.
    pub fn cycle(&mut self, now: Duration, sensors: &BodySensors) -> CycleOutput {
        let mut events = std::mem::take(&mut self.pending_events);
        self.run_watchdog(now, &mut events);
        let health = self.health.update(now, &sensors.status, &sensors.battery);
        self.react_to_health(now, health, &mut events);
        self.relax_if_seated(now);
        self.last_imu = sensors.imu;
        self.last_measured = sensors.position;
        self.detect_fall(now, sensors, &mut events);
        self.run_getup(now, sensors, &mut events);
        // The walk engine advances by the real time between body cycles (12 ms on LoLA), bounded so a stall
        // never makes the gait leap ahead.
        let dt = self
            .last_cycle
            .map_or(Duration::ZERO, |last| now.saturating_sub(last))
            .min(Duration::from_millis(50));
        self.last_cycle = Some(now);
        // Policies were learned on smoothed IMU readings (the playback paper's running mean of 5), so they
        // are evaluated on the same smoothing.
        self.smoothed_imu = self.imu_smoother.push(&sensors.imu);
        self.steer(now, dt.as_secs_f64(), sensors);
        self.walk_output = if self.is_walking() {
            let mut output = self.walk.step(dt);
            let target = self.live_placement.at(now).plus(self.policy_placement());
            output.legs = self.placer.apply(&output.legs, target, dt.as_secs_f64());
            Some(output)
        } else {
            None
        };
        // The stabiliser's filters run every cycle, so they have settled when a walk starts; it adds
        // offsets only while a walk program reports a phase.
        self.balancer
            .update(&self.config.balance, dt.as_secs_f64(), &sensors.imu);
        let phase = self.walk_output.as_ref().and_then(|output| output.phase);
        self.balance_offsets = self
            .balancer
            .offsets(&self.config.balance, phase.as_ref(), &sensors.imu);
        if let Some(tag) = self.walk_output.as_ref().and_then(|output| output.switched_to) {
            // A requested switch takes effect at the walk engine's next cycle boundary.
            self.pending_gait = None;
            self.gait = tag;
            events.push(AgentEvent::GaitSwitched(tag));
        }
        let mut requested = self.requested_actuation(now, sensors);
        self.health.limit_stiffness(&mut requested.stiffness);
        let limiter = self.limiter.get_or_insert_with(|| {
            ActuationLimiter::new(
                &Actuation {
                    position: sensors.position,
                    stiffness: sensors.stiffness,
                },
                self.config.limiter,
            )
        });
        if self.program == ProgramKind::Relaxed {
            limiter.reset_to(&requested);
        }
        let (actuation, outcome) = limiter.limit(&requested);
        match outcome {
            LimitOutcome::Applied { clamped, .. } => {
                self.unreported_clamps = self.unreported_clamps.saturating_add(clamped);
                self.total_clamps = self.total_clamps.saturating_add(clamped);
            }
            LimitOutcome::Rejected(_) => self.counters.rejected_actuations += 1,
        }
        if self.unreported_clamps > 0 && now.saturating_sub(self.last_clamp_report) >= CLAMP_REPORT_INTERVAL {
            events.push(AgentEvent::LimitClamps {
                count: self.unreported_clamps,
            });
            self.unreported_clamps = 0;
            self.last_clamp_report = now;
        }
        let frame = self.frame(now, sensors, &actuation);
        self.sequence += 1;
        let leds = leds::status_leds(&frame.agent, self.link_health(now), now);
        CycleOutput {
            actuation,
            frame,
            events,
            leds,
        }
    }

    /// The heading estimate, the walk request and the heading hold's correction for this cycle's step.
    fn steer(&mut self, now: Duration, dt: f64, sensors: &BodySensors) {
        // The bias is learned only once the pose is reached and the body has settled: the move into it
        // turns the torso, and a mean taken over that turn is a wrong bias (`robot::heading`).
        let settled = self.transition.is_none_or(|transition| {
            now >= transition.started + transition.duration + crate::heading::SETTLE
        });
        let still = settled && matches!(self.program, ProgramKind::Stand | ProgramKind::Sit);
        self.heading.update(dt, &sensors.imu, still);
        if self.program != ProgramKind::Gait {
            self.heading.end_walk();
            return;
        }
        if self.heading.setpoint().is_none() {
            self.heading.begin_walk();
        }
        self.walk.set_request(self.walk_request.at(now));
        let commanded_turn = self
            .walk
            .executed_velocity()
            .map_or(0.0, |velocity| f64::from(velocity.turn));
        let correction = self.heading.correction(dt, commanded_turn);
        self.walk.set_turn_correction(correction);
    }

    fn push_event(&mut self, event: AgentEvent) {
        // A flood of bad datagrams must not grow memory: beyond a cycle's worth, only counters remain.
        if self.pending_events.len() < 16 {
            self.pending_events.push(event);
        }
    }

    fn is_walking(&self) -> bool {
        matches!(self.program, ProgramKind::Gait | ProgramKind::Playback)
    }

    fn current_target(&self) -> Joints<f32> {
        self.limiter
            .as_ref()
            .map_or_else(stand_pose, |limiter| limiter.previous().position)
    }

    fn begin_pose(&mut self, now: Duration, program: ProgramKind) {
        self.getup = None;
        // The next walk starts from the stand again, as the engine's blend expects.
        self.walk = WalkEngine::new();
        self.walk_output = None;
        self.placer.reset();
        self.balancer.reset();
        self.balance_offsets = protocol::LegJoints::default();
        let to = if program == ProgramKind::Sit {
            sit_pose()
        } else {
            stand_pose()
        };
        self.transition = Some(PoseTransition {
            from: self.current_target(),
            to,
            started: now,
            duration: self.config.pose_transition,
        });
        self.program = program;
    }

    fn run_watchdog(&mut self, now: Duration, events: &mut Vec<AgentEvent>) {
        let activity = Activity {
            walking: self.is_walking(),
            stiff: self.program != ProgramKind::Relaxed,
        };
        let Some(state) = self.watchdog.update(now, activity) else {
            return;
        };
        events.push(AgentEvent::Watchdog(state));
        if self.arm == ArmState::Armed {
            self.arm = ArmState::Disarmed;
        }
        // A half-risen robot can neither stand nor sit: it goes down softly and relaxes, lying.
        if self.abort_getup(now) {
            events.push(AgentEvent::GetUp(protocol::GetUpEvent::Aborted(
                "the station's heartbeats stopped".to_owned(),
            )));
            return;
        }
        match state {
            WatchdogState::Nominal => {}
            WatchdogState::HoldingStand => self.begin_pose(now, ProgramKind::Stand),
            WatchdogState::SittingDown => {
                self.begin_pose(now, ProgramKind::Sit);
                if let Some(transition) = &mut self.transition {
                    transition.duration = self.config.watchdog.sit_duration;
                }
            }
            WatchdogState::Seated => {
                self.program = ProgramKind::Relaxed;
                self.transition = None;
            }
        }
    }

    fn requested_actuation(&self, now: Duration, sensors: &BodySensors) -> Actuation {
        if let Some(protective) = self.fall.actuation(&self.config.fall) {
            return protective;
        }
        match self.program {
            ProgramKind::Relaxed => Actuation {
                position: sensors.position,
                stiffness: Joints::splat(0.0),
            },
            ProgramKind::Stand | ProgramKind::Sit => {
                let fallback = if self.program == ProgramKind::Sit {
                    sit_pose()
                } else {
                    stand_pose()
                };
                let position = self.transition.map_or(fallback, |transition| transition.at(now));
                Actuation {
                    position,
                    stiffness: active_stiffness(),
                }
            }
            ProgramKind::GetUp => self.getup.as_ref().map_or(
                Actuation {
                    position: sensors.position,
                    stiffness: Joints::splat(0.0),
                },
                |motion| motion.actuation(),
            ),
            ProgramKind::Gait | ProgramKind::Playback => {
                let mut position = stand_pose();
                if let Some(output) = &self.walk_output {
                    position.legs = output.legs.map(|value| value as f32);
                    position.hip_yaw_pitch = output.hip_yaw_pitch as f32;
                }
                let correction = add(self.correction.at(now), self.policy_correction());
                let offsets = correction.to_leg_offsets();
                position.legs = position.legs.zip_with(offsets, |value, delta| value + delta);
                position.legs = position
                    .legs
                    .zip_with(self.balance_offsets, |value, delta| value + delta as f32);
                Actuation {
                    position,
                    stiffness: active_stiffness(),
                }
            }
        }
    }

    fn policy_correction(&self) -> HipCorrection {
        match &self.policy {
            Some(policy) => control::policy::evaluate(policy, &self.smoothed_imu, self.sequence),
            None => HipCorrection::default(),
        }
    }

    fn policy_placement(&self) -> FootPlacement {
        match &self.policy {
            Some(policy) => control::policy::evaluate_feet(policy, &self.smoothed_imu, self.sequence),
            None => FootPlacement::ZERO,
        }
    }

    fn frame(&self, now: Duration, sensors: &BodySensors, actuation: &Actuation) -> SensorFrame {
        SensorFrame {
            sequence: self.sequence,
            robot_time_ns: duration_ns(now),
            phase: self.walk_output.as_ref().and_then(|output| output.phase),
            imu: sensors.imu,
            position: sensors.position,
            // What was just limited and is about to be written to LoLA, not what was requested.
            target: Some(JointTargets {
                position: actuation.position,
            }),
            stiffness: actuation.stiffness,
            current: sensors.current,
            temperature: sensors.temperature,
            status: sensors.status,
            fsr: sensors.fsr,
            battery: sensors.battery,
            agent: self.state(),
        }
    }
}

fn add(a: HipCorrection, b: HipCorrection) -> HipCorrection {
    HipCorrection {
        left_roll: a.left_roll + b.left_roll,
        left_pitch: a.left_pitch + b.left_pitch,
        right_roll: a.right_roll + b.right_roll,
        right_pitch: a.right_pitch + b.right_pitch,
    }
}

/// A command that arrives after its expiry was already reported to the operator as timed out; running it
/// now would surprise them (an `Arm` seconds after "no answer"). Stopping commands run regardless.
fn refuse_if_expired(now: Duration, envelope: &CommandEnvelope) -> Result<(), NackReason> {
    let robot_time_ns = duration_ns(now);
    if robot_time_ns > envelope.expires_at_robot_ns && !envelope.command.is_safe_when_late() {
        return Err(NackReason::Expired {
            expires_at_robot_ns: envelope.expires_at_robot_ns,
            robot_time_ns,
        });
    }
    Ok(())
}

fn duration_ns(time: Duration) -> u64 {
    u64::try_from(time.as_nanos()).unwrap_or(u64::MAX)
}

#[cfg(test)]
mod fall_tests;
#[cfg(test)]
mod getup_tests;
#[cfg(test)]
mod tests;
