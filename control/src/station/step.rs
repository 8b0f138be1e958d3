//! The station's step: operator events become commands, the link is kept alive with heartbeats and
//! correction datagrams, and gait switches are decided.

use std::time::Duration;

use protocol::{
    ArmState, Command, CorrectionPolicy, FootPlacement, GaitParameters, GaitTag, HipCorrection, SensorFrame,
    StationDatagram, WalkCycle, WalkProgram, WalkVelocity, WatchdogState,
};

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use super::io::{OperatorEvent, StepOutput, SwitchCause, Tick};
use super::terrain::{Recognition, TerrainSetup, gait_for};
use crate::imu_calibration::ImuCalibration;
use crate::tdsm::Terrain;

/// The gait database entries the station chooses between.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct GaitChoices {
    /// Flat ground.
    pub flat: GaitParameters,
    /// Uphill.
    pub uphill: GaitParameters,
    /// Downhill.
    pub downhill: GaitParameters,
}

impl GaitChoices {
    /// The parameters for a database tag; `None` for tags that are not database entries.
    pub fn get(&self, tag: GaitTag) -> Option<GaitParameters> {
        match tag {
            GaitTag::Flat => Some(self.flat),
            GaitTag::Uphill => Some(self.uphill),
            GaitTag::Downhill => Some(self.downhill),
            GaitTag::None | GaitTag::Custom => None,
        }
    }
}

/// Who picks the gait.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GaitMode {
    /// Terrain recognition.
    Automatic,
    /// The operator.
    Forced(GaitTag),
}

/// How the robot walks when the operator says "walk".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
// `remote = "Self"` keeps serde's derived code for the wire (see `protocol::log_form`); schemars
// would name the schema after it.
#[serde(remote = "Self")]
#[schemars(rename = "WalkSource")]
#[serde(rename_all = "snake_case")]
pub enum WalkSource {
    /// The analytical gait from the database.
    #[serde(alias = "Gait")]
    Gait,
    /// A recorded walk cycle.
    #[serde(alias = "Playback")]
    Playback(WalkCycle),
}

/// Timing and the walk setup of a station. It is recorded at the start of every log, so replay rebuilds
/// exactly the station that made the decisions.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StationConfig {
    /// Heartbeat period (10 Hz).
    pub heartbeat_period: Duration,
    /// Period of correction datagrams while walking or demonstrating. They double as the keep-alive the
    /// agent's watchdog expects, so this must stay well under its 0.5 s setpoint timeout.
    pub correction_period: Duration,
    /// How long the agent applies a live correction before it decays to zero.
    pub correction_validity: Duration,
    /// Gait database.
    pub gaits: GaitChoices,
    /// What "walk" means.
    pub walk: WalkSource,
    /// A policy uploaded to the agent before the first walk.
    pub policy: Option<CorrectionPolicy>,
    /// The gait used before terrain recognition has decided.
    pub initial_gait: GaitTag,
    /// Terrain recognition; `None` walks with the operator's (or the initial) gait.
    pub terrain: Option<TerrainSetup>,
    /// Why `terrain` is `None`, for the operator (e.g. no model for this gait timing).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain_unavailable: Option<String>,
    /// The robot's IMU offsets, subtracted from the readings terrain recognition sees
    /// ([`crate::imu_calibration`]); `None` (and logs written before it existed) recognises the raw
    /// readings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub imu_calibration: Option<ImuCalibration>,
}

impl StationConfig {
    /// Default timing around a gait database.
    pub fn new(gaits: GaitChoices) -> Self {
        StationConfig {
            heartbeat_period: Duration::from_millis(100),
            correction_period: Duration::from_millis(20),
            correction_validity: Duration::from_millis(100),
            gaits,
            walk: WalkSource::Gait,
            policy: None,
            initial_gait: GaitTag::Flat,
            terrain: None,
            terrain_unavailable: None,
            imu_calibration: None,
        }
    }
}

/// The station's decision state.
#[derive(Debug, Clone)]
pub struct Station {
    config: StationConfig,
    mode: GaitMode,
    gait: GaitTag,
    walking: bool,
    policy_uploaded: bool,
    heartbeat_sequence: u64,
    next_heartbeat: Duration,
    correction_sequence: u64,
    next_correction: Duration,
    steer: Option<WalkVelocity>,
    steer_sequence: u64,
    /// The demonstrated foot placement, sent beside the hip correction (issue 24); see
    /// [`Station::set_demonstrated_placement`].
    placement: Option<FootPlacement>,
    placement_sequence: u64,
    recognition: Recognition,
    terrain_label: Option<Terrain>,
}

impl Station {
    /// A station that is not walking, with terrain recognition choosing the gait.
    pub fn new(config: StationConfig) -> Self {
        let gait = config.initial_gait;
        let mut recognition = Recognition::new(config.terrain.as_ref(), config.imu_calibration);
        if config.terrain.is_none() {
            recognition.set_unavailable(config.terrain_unavailable.clone());
        }
        Station {
            recognition,
            config,
            mode: GaitMode::Automatic,
            gait,
            walking: false,
            policy_uploaded: false,
            heartbeat_sequence: 0,
            next_heartbeat: Duration::ZERO,
            correction_sequence: 0,
            next_correction: Duration::ZERO,
            steer: None,
            steer_sequence: 0,
            placement: None,
            placement_sequence: 0,
            terrain_label: None,
        }
    }

    /// The configuration it was built from.
    pub fn config(&self) -> &StationConfig {
        &self.config
    }

    /// Whether the station believes the robot is walking.
    pub fn walking(&self) -> bool {
        self.walking
    }

    /// The gait the station wants.
    pub fn gait(&self) -> GaitTag {
        self.gait
    }

    /// Why terrain recognition is off: a model that cannot be used, or none for this gait timing.
    pub fn recognition_problem(&self) -> Option<&str> {
        self.recognition.problem()
    }

    /// Who picks the gait.
    pub fn mode(&self) -> GaitMode {
        self.mode
    }

    /// The demonstrator's foot placement from now on (`None`: nobody demonstrates one). It is sent as
    /// `StationDatagram::FootPlacement` with each hip correction, at the same period and validity, so it
    /// reaches the agent in sync with the hips; a placement that is not finite is sent as zero.
    pub fn set_demonstrated_placement(&mut self, placement: Option<FootPlacement>) {
        self.placement = placement;
    }

    /// One step. `out` is cleared first; its buffers are reused.
    pub fn step(&mut self, tick: &Tick<'_>, out: &mut StepOutput) {
        out.clear();
        if let Some(frame) = tick.sensors {
            self.follow_agent(frame);
            if let Some(estimate) = self.recognition.observe(frame) {
                if estimate.switched {
                    self.recognised_gait(gait_for(estimate.decision), out);
                }
                out.telemetry.terrain = Some(estimate);
            }
        }
        for event in tick.events {
            self.handle_event(*event, out);
        }
        if !self.walking {
            // A walk that ended forgets its request: the next one cruises until the operator steers.
            self.steer = None;
        }
        self.keep_alive(tick, out);
        out.telemetry.walking = self.walking;
        out.telemetry.steer = self.steer.filter(|_| self.walking);
        out.telemetry.gait = self.gait;
        out.telemetry.automatic = self.mode == GaitMode::Automatic;
        out.telemetry.terrain_label = self.terrain_label;
    }

    /// Ask for a gait chosen by terrain recognition; ignored while the operator forces one.
    pub fn recognised_gait(&mut self, tag: GaitTag, out: &mut StepOutput) {
        if self.mode == GaitMode::Automatic {
            self.switch_gait(tag, SwitchCause::TerrainRecognised, out);
        }
    }

    /// A failsafe on the agent ends the walk on the station too: the operator must re-arm and walk again,
    /// so nothing resumes by itself.
    fn follow_agent(&mut self, frame: &SensorFrame) {
        let agent = frame.agent;
        if agent.arm != ArmState::Armed || agent.watchdog != WatchdogState::Nominal || agent.fall_detected {
            self.walking = false;
        }
    }

    fn handle_event(&mut self, event: OperatorEvent, out: &mut StepOutput) {
        match event {
            OperatorEvent::EmergencyStop => {
                self.walking = false;
                out.commands.push(Command::EmergencyStop);
            }
            OperatorEvent::Arm => out.commands.push(Command::Arm),
            OperatorEvent::Disarm => {
                self.walking = false;
                out.commands.push(Command::Disarm);
            }
            OperatorEvent::Walk => self.start_walking(out),
            OperatorEvent::Stand => {
                self.walking = false;
                out.commands.push(Command::SetWalkProgram(WalkProgram::Stand));
            }
            OperatorEvent::Sit => {
                self.walking = false;
                out.commands.push(Command::SetWalkProgram(WalkProgram::Sit));
            }
            OperatorEvent::Relax => {
                self.walking = false;
                out.commands.push(Command::Relax);
            }
            OperatorEvent::ForceGait(tag) => {
                self.mode = GaitMode::Forced(tag);
                self.switch_gait(tag, SwitchCause::Operator, out);
            }
            OperatorEvent::AutomaticGait => self.mode = GaitMode::Automatic,
            OperatorEvent::LabelTerrain(label) => self.terrain_label = label,
            OperatorEvent::GetUp => {
                self.walking = false;
                out.commands.push(Command::GetUp);
            }
            OperatorEvent::ForceRelax => {
                self.walking = false;
                out.commands.push(Command::ForceRelax);
            }
            OperatorEvent::TakeControl => {
                // The agent disarms on every change of hands and forgets the old station's policy.
                self.walking = false;
                self.policy_uploaded = false;
                out.commands.push(Command::TakeControl);
            }
            OperatorEvent::ReleaseControl => {
                self.walking = false;
                self.policy_uploaded = false;
                out.commands.push(Command::ReleaseControl);
            }
            OperatorEvent::Steer(velocity) => {
                if velocity.is_finite() {
                    self.steer = Some(velocity);
                }
            }
        }
    }

    fn start_walking(&mut self, out: &mut StepOutput) {
        if let (Some(policy), false) = (&self.config.policy, self.policy_uploaded) {
            out.commands.push(Command::UploadPolicy(policy.clone()));
            self.policy_uploaded = true;
        }
        let program = match &self.config.walk {
            WalkSource::Playback(cycle) => Some(WalkProgram::Playback(cycle.clone())),
            WalkSource::Gait => self
                .config
                .gaits
                .get(self.gait)
                .map(|parameters| WalkProgram::Gait {
                    tag: self.gait,
                    parameters,
                }),
        };
        if let Some(program) = program {
            self.walking = true;
            out.commands.push(Command::SetWalkProgram(program));
        }
    }

    fn switch_gait(&mut self, tag: GaitTag, reason: SwitchCause, out: &mut StepOutput) {
        let Some(parameters) = self.config.gaits.get(tag) else {
            return;
        };
        if tag == self.gait {
            return;
        }
        self.gait = tag;
        out.telemetry.gait_switch = Some((tag, reason));
        if self.walking && self.config.walk == WalkSource::Gait {
            out.commands.push(Command::SwitchGait { tag, parameters });
        }
    }

    fn keep_alive(&mut self, tick: &Tick<'_>, out: &mut StepOutput) {
        if tick.time >= self.next_heartbeat {
            self.heartbeat_sequence += 1;
            out.datagrams.push(StationDatagram::Heartbeat {
                sequence: self.heartbeat_sequence,
                station_time_ns: duration_ns(tick.time),
            });
            self.next_heartbeat = tick.time + self.config.heartbeat_period;
        }
        let correcting = self.walking || tick.demonstration.is_some();
        if correcting && tick.time >= self.next_correction {
            if let Some(velocity) = self.steer.filter(|_| self.walking) {
                // The request shares the corrections' period and validity: both keep the walk alive.
                self.steer_sequence += 1;
                out.datagrams.push(StationDatagram::WalkVelocity {
                    sequence: self.steer_sequence,
                    velocity,
                    valid_for_ms: u32::try_from(self.config.correction_validity.as_millis())
                        .unwrap_or(u32::MAX),
                });
            }
            self.correction_sequence += 1;
            let correction = tick
                .demonstration
                .filter(HipCorrection::is_finite)
                .unwrap_or_default();
            out.datagrams.push(StationDatagram::Correction {
                sequence: self.correction_sequence,
                correction,
                valid_for_ms: u32::try_from(self.config.correction_validity.as_millis()).unwrap_or(u32::MAX),
            });
            if let Some(placement) = self.placement {
                self.placement_sequence += 1;
                out.datagrams.push(StationDatagram::FootPlacement {
                    sequence: self.placement_sequence,
                    placement: if placement.is_finite() {
                        placement
                    } else {
                        FootPlacement::ZERO
                    },
                    valid_for_ms: u32::try_from(self.config.correction_validity.as_millis())
                        .unwrap_or(u32::MAX),
                });
            }
            self.next_correction = tick.time + self.config.correction_period;
        }
    }
}

fn duration_ns(time: Duration) -> u64 {
    u64::try_from(time.as_nanos()).unwrap_or(u64::MAX)
}

protocol::log_tagged_enum!(WalkSource);
