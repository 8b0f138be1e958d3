//! [`UiSnapshot`]: everything the screen shows, as plain data. The runtime fills it and publishes it; the
//! view only reads it, so the UI never waits on the network and a replay can drive the same screen.

use std::time::Duration;

use protocol::{AgentState, JointId, LegJoints, SensorFrame, TorsoAngles};

use super::events::EventLog;
use super::imu::{ImuHistory, NonFiniteImu};
use super::pad_status::PadStatus;
use super::review::ReviewStatus;
use super::telemetry::{GaitStatus, TerrainStatus};

/// The link's health as the operator should read it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LinkState {
    /// No connection yet.
    #[default]
    Connecting,
    /// Frames are arriving.
    Connected,
    /// No frame for too long (about 3.5 s by ground-station convention).
    Lost,
    /// Connected, but version or schema differ: telemetry only, no control.
    TelemetryOnly,
    /// Connected, but another station controls the robot (or nobody does): read-only until this one
    /// takes control. [`LinkStatus::holder`] names the station in control.
    ReadOnly,
    /// No link: the robot is simulated in this process (the loopback simulator).
    InProcess,
}

/// Link statistics.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinkStatus {
    /// Connected, lost, ...
    pub state: LinkState,
    /// Time since the last sensor frame arrived (the runtime republishes while the link is lost so this
    /// keeps counting).
    pub since_last_frame: Option<Duration>,
    /// Median heartbeat round-trip time.
    pub round_trip_median: Option<Duration>,
    /// 99th-percentile heartbeat round-trip time.
    pub round_trip_p99: Option<Duration>,
    /// Fraction of sensor frames lost recently, 0..1 (from sequence gaps).
    pub loss_fraction: f32,
    /// While [`LinkState::ReadOnly`]: the station in control, shortened for people (`None`: nobody).
    pub holder: Option<ShortFingerprint>,
    /// While not connected: why the last attempt failed, for the operator, and how many attempts have
    /// failed in a row.
    pub problem: Option<(String, u64)>,
}

/// A fingerprint as the screen shows it (the first 8 and last 4 hex digits), stored inline so the
/// snapshot stays `Copy`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ShortFingerprint {
    head: [u8; 8],
    tail: [u8; 4],
}

impl ShortFingerprint {
    /// Shorten a hex fingerprint; `None` if it is not ASCII hex of at least 12 digits.
    pub fn of(fingerprint: &str) -> Option<Self> {
        let bytes = fingerprint.as_bytes();
        if bytes.len() < 12 || !bytes.iter().all(u8::is_ascii_hexdigit) {
            return None;
        }
        let mut short = ShortFingerprint::default();
        short.head.copy_from_slice(&bytes[..8]);
        short.tail.copy_from_slice(&bytes[bytes.len() - 4..]);
        Some(short)
    }
}

impl std::fmt::Display for ShortFingerprint {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let text = |bytes: &[u8]| bytes.iter().map(|&byte| char::from(byte)).collect::<String>();
        write!(formatter, "{}…{}", text(&self.head), text(&self.tail))
    }
}

/// What is at the other end of the link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RobotKind {
    /// The loopback simulator: terrain changes and pushes are available.
    #[default]
    Simulator,
    /// A real NAO.
    Real,
}

/// The hottest joint, for the header.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointHeat {
    /// Which joint.
    pub joint: JointId,
    /// Its motor temperature, °C.
    pub temperature_celsius: f32,
}

/// The robot's identity and health.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RobotStatus {
    /// Simulator or real.
    pub kind: RobotKind,
    /// LoLA's Body ID.
    pub body_id: String,
    /// State of charge, 0..1.
    pub battery_charge: Option<f32>,
    /// The hottest joint.
    pub hottest_joint: Option<JointHeat>,
}

pub use session::record::RecordingStatus;

/// The measured pose the stick figures are drawn from.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PoseStatus {
    /// Measured leg joints, rad.
    pub legs: LegJoints<f32>,
    /// Torso roll and pitch, rad.
    pub torso: TorsoAngles,
    /// Whether a frame has filled the pose: before the first one there is nothing to draw, and a
    /// standing figure drawn from no data would lie.
    pub measured: bool,
}

/// Everything the screen shows.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct UiSnapshot {
    /// Session time the snapshot was taken at (log time in review).
    pub session_time: Duration,
    /// Link health.
    pub link: LinkStatus,
    /// The robot.
    pub robot: RobotStatus,
    /// The agent's own report: armed state, program, watchdog.
    pub agent: AgentState,
    /// The recorder.
    pub recording: RecordingStatus,
    /// The seven classifier signals.
    pub imu: ImuHistory,
    /// Terrain recognition.
    pub terrain: TerrainStatus,
    /// Gait selection.
    pub gait: GaitStatus,
    /// Gamepad and corrections.
    pub pad: PadStatus,
    /// Measured pose.
    pub pose: PoseStatus,
    /// Recent events.
    pub events: EventLog,
    /// Distance and speed (the simulator's ground truth; `None` on a real robot, which has no measure).
    pub motion: Option<super::motion::MotionStatus>,
    /// The last frame's per-joint readings (`None` before the first frame).
    pub joints: Option<super::joints::JointReadings>,
    /// The last frame's foot pressure, kg per sensor (`None` before the first frame, or when a value was
    /// not finite).
    pub feet: Option<protocol::Fsr>,
    /// Present only in review mode.
    pub review: Option<ReviewStatus>,
    /// The operator's walk request: commanded, sent, measured, and the speed limit.
    pub drive: super::drive::DriveStatus,
}

impl UiSnapshot {
    /// Take in one sensor frame: IMU history, pose, agent state, battery and the hottest joint. A frame
    /// with a non-finite IMU reading updates nothing and is reported, so one bad frame cannot put NaN on
    /// screen.
    pub fn apply_frame(&mut self, frame: &SensorFrame) -> Result<(), NonFiniteImu> {
        self.imu.push(&frame.imu)?;
        self.agent = frame.agent;
        if frame
            .position
            .legs
            .to_array()
            .iter()
            .all(|value| value.is_finite())
        {
            self.pose.legs = frame.position.legs;
            self.pose.measured = true;
        }
        self.joints = Some(super::joints::JointReadings::of(frame));
        self.feet = frame
            .fsr
            .to_array()
            .iter()
            .all(|value| value.is_finite())
            .then_some(frame.fsr);
        self.pose.torso = frame.imu.angles;
        if frame.battery.charge.is_finite() {
            self.robot.battery_charge = Some(frame.battery.charge.clamp(0.0, 1.0));
        }
        self.robot.hottest_joint = hottest_joint(frame);
        if let Some(phase) = frame.phase {
            self.gait.phase = Some(phase);
        }
        Ok(())
    }
}

fn hottest_joint(frame: &SensorFrame) -> Option<JointHeat> {
    let temperatures = frame.temperature.to_lola_array();
    JointId::ALL
        .iter()
        .zip(temperatures)
        .filter(|(_, temperature)| temperature.is_finite())
        .max_by(|(_, a), (_, b)| a.total_cmp(b))
        .map(|(joint, temperature)| JointHeat {
            joint: *joint,
            temperature_celsius: temperature,
        })
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::ArmState;

    #[test]
    fn apply_frame_fills_pose_agent_battery_and_hottest_joint() {
        let mut frame = SensorFrame::default();
        frame.temperature.legs.left.knee_pitch = 61.0;
        frame.temperature.head_yaw = f32::NAN;
        frame.position.legs.right.hip_pitch = -0.4;
        frame.battery.charge = 0.8;
        frame.agent.arm = ArmState::Armed;
        let mut snapshot = UiSnapshot::default();
        assert!(snapshot.apply_frame(&frame).is_ok());
        assert_eq!(snapshot.agent.arm, ArmState::Armed);
        assert_eq!(snapshot.pose.legs.right.hip_pitch, -0.4);
        assert_eq!(snapshot.robot.battery_charge, Some(0.8));
        assert_eq!(
            snapshot.robot.hottest_joint.map(|heat| heat.joint),
            Some(JointId::LKneePitch)
        );
    }

    #[test]
    fn apply_frame_refuses_nan_imu() {
        let mut frame = SensorFrame::default();
        frame.imu.accelerometer.z = f32::NAN;
        frame.agent.arm = ArmState::Armed;
        let mut snapshot = UiSnapshot::default();
        assert!(snapshot.apply_frame(&frame).is_err());
        assert_eq!(snapshot.agent.arm, ArmState::Disarmed);
    }
}
