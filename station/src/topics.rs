//! The station's log topics and the record types that are not protocol messages.
//!
//! Replay needs every input of the core: sensor frames are on `/robot/sensors` (joined by sequence), and
//! each step's remaining inputs (time, operator events, the demonstration correction) are on
//! `/station/inputs`; what the core decided is on `/station/outputs`, so `logs replay --verify` can compare.

use logs::topic::Topic;
use protocol::{AgentEvent, Command, GaitTag, HipCorrection, Reply, SensorFrame, StationDatagram};
use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

use control::station::OperatorEvent;

/// Simulator ground truth, kept off the sensor topics so no controller can read it by accident.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct GroundTruthRecord {
    /// Simulated time, s.
    pub time_s: f64,
    /// Distance along the course, m.
    pub distance_m: f64,
    /// Index of the course segment under the torso.
    pub segment: usize,
    /// The terrain label under the robot: `uphill`, `flat` or `downhill`.
    pub terrain: TerrainLabel,
    /// Signed ground slope under the torso, degrees.
    pub slope_deg: f64,
    /// True torso roll, rad.
    pub torso_roll: f64,
    /// True torso pitch, rad.
    pub torso_pitch: f64,
    /// Whether the robot has fallen.
    pub fallen: bool,
    /// The sensor frame this truth belongs to.
    pub sequence: u64,
}

/// A terrain label, as data sets and the classifier name them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, JsonSchema)]
#[serde(rename_all = "snake_case")]
#[allow(missing_docs)]
pub enum TerrainLabel {
    Uphill,
    Flat,
    Downhill,
}

/// One step's inputs other than the sensor frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StepInputRecord {
    /// The step's time on the station clock, ns.
    pub time_ns: u64,
    /// The sequence of the sensor frame the step saw, if any.
    pub sensor_sequence: Option<u64>,
    /// The demonstration correction, if a human (or the scripted demonstrator) was correcting.
    pub demonstration: Option<HipCorrection>,
    /// Operator events, in order.
    pub events: Vec<OperatorEvent>,
}

/// One step's outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct StepOutputRecord {
    /// The step's time, ns.
    pub time_ns: u64,
    /// Commands sent, in order.
    pub commands: Vec<Command>,
    /// Datagrams sent.
    pub datagrams: Vec<StationDatagram>,
    /// Whether the station believes the robot walks.
    pub walking: bool,
    /// The gait the station wants.
    pub gait: GaitTag,
    /// A gait switch decided this step, and why.
    pub gait_switch: Option<GaitSwitchRecord>,
    /// The phase terrain recognition classified this step.
    pub terrain: Option<control::station::TerrainEstimate>,
}

impl StepOutputRecord {
    /// The record of the core's `output` for the step at `time_ns`: what every mode logs and what replay
    /// recomputes and compares.
    pub fn from_output(time_ns: u64, output: &control::station::StepOutput) -> Self {
        let telemetry = &output.telemetry;
        StepOutputRecord {
            time_ns,
            commands: output.commands.clone(),
            datagrams: output.datagrams.clone(),
            walking: telemetry.walking,
            gait: telemetry.gait,
            gait_switch: telemetry
                .gait_switch
                .map(|(gait, reason)| GaitSwitchRecord { gait, reason }),
            terrain: telemetry.terrain,
        }
    }
}

/// A gait switch and its reason.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct GaitSwitchRecord {
    /// The new gait.
    pub gait: GaitTag,
    /// Why.
    pub reason: control::station::SwitchCause,
}

/// The station's topics.
#[derive(Debug, Clone)]
pub struct Topics {
    /// Sensor frames as received.
    pub sensors: Topic<SensorFrame>,
    /// Simulator ground truth.
    pub ground_truth: Topic<GroundTruthRecord>,
    /// Step inputs.
    pub inputs: Topic<StepInputRecord>,
    /// Step outputs.
    pub outputs: Topic<StepOutputRecord>,
    /// Acks and nacks.
    pub replies: Topic<Reply>,
    /// Agent events.
    pub agent_events: Topic<AgentEvent>,
    /// The station core's configuration, once at the start.
    pub config: Topic<control::station::StationConfig>,
}

impl Default for Topics {
    fn default() -> Self {
        Topics {
            sensors: Topic::new("/robot/sensors"),
            ground_truth: Topic::new("/sim/ground_truth"),
            inputs: Topic::new("/station/inputs"),
            outputs: Topic::new("/station/outputs"),
            replies: Topic::new("/agent/replies"),
            agent_events: Topic::new("/agent/events"),
            config: Topic::new("/station/config"),
        }
    }
}
