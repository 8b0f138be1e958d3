//! What goes into and comes out of one station step.

use std::time::Duration;

use protocol::{Command, GaitTag, HipCorrection, SensorFrame, StationDatagram, WalkVelocity};
use serde::{Deserialize, Serialize};

use crate::tdsm::Terrain;

/// Something the operator asked for (a key in the UI, a pad button, a scripted session).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
// `remote = "Self"` keeps serde's derived code for the wire (see `protocol::log_form`); schemars
// would name the schema after it.
#[serde(remote = "Self")]
#[schemars(rename = "OperatorEvent")]
#[serde(rename_all = "snake_case")]
pub enum OperatorEvent {
    /// Latching emergency stop.
    #[serde(alias = "EmergencyStop")]
    EmergencyStop,
    /// Allow motion (also re-arms after a failsafe).
    #[serde(alias = "Arm")]
    Arm,
    /// Refuse motion; clears a latched emergency stop.
    #[serde(alias = "Disarm")]
    Disarm,
    /// Start walking with the current gait choice.
    #[serde(alias = "Walk")]
    Walk,
    /// Stop walking and hold a stand.
    #[serde(alias = "Stand")]
    Stand,
    /// Sit down.
    #[serde(alias = "Sit")]
    Sit,
    /// Remove stiffness.
    #[serde(alias = "Relax")]
    Relax,
    /// Override terrain recognition with this gait.
    #[serde(alias = "ForceGait")]
    ForceGait(GaitTag),
    /// Let terrain recognition choose the gait again.
    #[serde(alias = "AutomaticGait")]
    AutomaticGait,
    /// The operator's label for the ground under the robot from now on; `None` clears it. It changes no
    /// decision. It exists so that logs recorded on a real robot, which has no simulator ground truth, carry
    /// the terrain they were walked on: it is recorded with the step's inputs, and `station tdsm train`
    /// labels the frames after it.
    #[serde(alias = "LabelTerrain")]
    LabelTerrain(Option<Terrain>),
    /// Remove stiffness even from a standing robot (the operator confirmed it may collapse).
    #[serde(alias = "ForceRelax")]
    ForceRelax,
    /// Get up after a fall (the robot must be armed and lying still on its front or back).
    GetUp,
    /// Take control of the robot from another station (the operator confirmed): the robot is disarmed.
    #[serde(alias = "TakeControl")]
    TakeControl,
    /// Give up control: the robot is disarmed and this station becomes read-only.
    #[serde(alias = "ReleaseControl")]
    ReleaseControl,
    /// The walk request from now on (sticks, keys, a scripted operator): the station sends it to the agent
    /// as `StationDatagram::WalkVelocity` every correction period while walking, valid for the correction
    /// validity, so it decays to zero on the robot when the station stops. Send
    /// [`WalkVelocity::ZERO`] on release, on a pad's disconnect and when the deadman lets go. A walk that
    /// ends (stand, sit, a stop, a failsafe) forgets it: the next walk cruises straight ahead at the gait's
    /// own speed until the operator steers again. See `protocol::steering` for the limits.
    #[serde(alias = "Steer")]
    Steer(WalkVelocity),
}

/// The inputs of one step.
#[derive(Debug, Clone, Copy)]
pub struct Tick<'a> {
    /// The station's clock (monotonic, or virtual in lockstep and replay).
    pub time: Duration,
    /// A sensor frame that arrived since the previous tick, if any.
    pub sensors: Option<&'a SensorFrame>,
    /// The human's demonstration correction, already gated by the deadman; `None` when nobody corrects.
    pub demonstration: Option<HipCorrection>,
    /// Operator actions since the previous tick, in order.
    pub events: &'a [OperatorEvent],
}

/// What the step decided, for the link, the log and the UI.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Telemetry {
    /// Whether the station believes the robot is walking.
    pub walking: bool,
    /// The gait the station wants now.
    pub gait: GaitTag,
    /// Whether the gait follows terrain recognition or is forced.
    pub automatic: bool,
    /// A gait switch decided this step, with the reason.
    pub gait_switch: Option<(GaitTag, SwitchCause)>,
    /// The phase terrain recognition classified this step, if one ended.
    pub terrain: Option<super::terrain::TerrainEstimate>,
    /// The operator's terrain label in force (see [`OperatorEvent::LabelTerrain`]).
    pub terrain_label: Option<Terrain>,
    /// The walk request the station sends (see [`OperatorEvent::Steer`]); `None` while it sends none.
    pub steer: Option<WalkVelocity>,
}

/// Why the station switched gait.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum SwitchCause {
    /// The operator forced the gait.
    #[serde(alias = "Operator")]
    Operator,
    /// Terrain recognition decided.
    #[serde(alias = "TerrainRecognised")]
    TerrainRecognised,
}

/// The outputs of one step. The caller owns it and passes it to every step, so its buffers are reused.
#[derive(Debug, Clone, Default)]
pub struct StepOutput {
    /// Commands for the reliable stream, in order.
    pub commands: Vec<Command>,
    /// Datagrams (heartbeats, corrections).
    pub datagrams: Vec<StationDatagram>,
    /// Decisions for the log and the UI.
    pub telemetry: Telemetry,
}

impl StepOutput {
    /// Empty the buffers, keeping their capacity.
    pub fn clear(&mut self) {
        self.commands.clear();
        self.datagrams.clear();
        self.telemetry = Telemetry::default();
    }
}

protocol::log_tagged_enum!(OperatorEvent);

/// How an operator event reads in the logs' `/events` and in the review's event list.
impl std::fmt::Display for OperatorEvent {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            OperatorEvent::EmergencyStop => formatter.write_str("emergency stop"),
            OperatorEvent::Arm => formatter.write_str("arm"),
            OperatorEvent::Disarm => formatter.write_str("disarm"),
            OperatorEvent::Walk => formatter.write_str("walk"),
            OperatorEvent::Stand => formatter.write_str("stand"),
            OperatorEvent::Sit => formatter.write_str("sit"),
            OperatorEvent::Relax => formatter.write_str("relax"),
            OperatorEvent::ForceGait(tag) => write!(formatter, "force the {tag} gait"),
            OperatorEvent::AutomaticGait => formatter.write_str("automatic gait choice"),
            OperatorEvent::LabelTerrain(Some(terrain)) => write!(formatter, "label the terrain {terrain}"),
            OperatorEvent::LabelTerrain(None) => formatter.write_str("clear the terrain label"),
            OperatorEvent::ForceRelax => formatter.write_str("force a relax (the robot may collapse)"),
            OperatorEvent::GetUp => formatter.write_str("get up"),
            OperatorEvent::TakeControl => formatter.write_str("take control"),
            OperatorEvent::ReleaseControl => formatter.write_str("release control"),
            OperatorEvent::Steer(velocity) => write!(
                formatter,
                "steer: forward {:.2} m/s, left {:.2} m/s, turn {:.2} rad/s",
                velocity.forward, velocity.left, velocity.turn
            ),
        }
    }
}

impl std::fmt::Display for SwitchCause {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter.write_str(match self {
            SwitchCause::Operator => "the operator forced it",
            SwitchCause::TerrainRecognised => "terrain recognition decided",
        })
    }
}
