//! The robot in 3-D: the NAO's kinematic tree as `foxglove.FrameTransforms`, its joint states and its URDF,
//! computed from each sensor frame, so Foxglove's 3-D panel draws the robot as it moved.
//!
//! - `/robot/transforms`: `odom` → `torso` from the IMU's roll and pitch and a yaw integrated from its
//!   gyroscope, the torso set down so that its lower sole touches the ground plane (x and y stay 0: the
//!   station has no odometry); then one transform per joint of [`nao::urdf::JOINTS`], parent link → child
//!   link at the measured angle. The frame names are the URDF's link names, so the URDF's visuals follow.
//! - `/sim/true_transforms`: `sim_world` → `torso_true`, the simulator's true torso pose, only when the
//!   robot is simulated here. It is a separate tree, named as truth, so no one mistakes it for an estimate.
//! - `/robot/joint_states`: ROS `sensor_msgs/JointState` fields (`name`, `position`, `velocity`,
//!   `effort`), the joints in LoLA order named as [`protocol::JointId::name`]. Foxglove's URDF layer reads
//!   this schema for its joint display and plots index it (`.position[10]` is LKneePitch); velocities are
//!   differences of consecutive measured positions.
//! - `/robot_description`: the URDF as `{ "data": … }`, which Foxglove's URDF layer loads by topic name.
//!
//! A [`BodyFrames`] keeps its buffers and refills them in place, so recording allocates nothing per frame.
//! It records every `every`-th sensor frame (the yaw is integrated over all of them).

use std::borrow::Cow;

use logs::event::FoxgloveTime;
use nao::urdf::{JOINT_COUNT, JOINTS, Pose, Quaternion};
use protocol::SensorFrame;
use protocol::joints::JOINT_NAMES;
use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::Serialize;

/// The fixed frame the estimated torso hangs from.
pub const ODOM_FRAME: &str = "odom";
/// The simulator's world frame.
pub const SIM_WORLD_FRAME: &str = "sim_world";
/// The simulator's true torso.
pub const TRUE_TORSO_FRAME: &str = "torso_true";

/// Record every third sensor frame: 27.8 Hz at the 12 ms LoLA cycle, smooth in Foxglove at a fraction of
/// the bytes (7.1 kB of JSON per recorded frame with the joint states, before compression).
pub const DEFAULT_EVERY: u32 = 3;

/// The longest step the yaw integration trusts, s: after a gap in the frames the yaw holds rather than
/// jumps by a rate sampled once.
const MAX_YAW_STEP_S: f64 = 0.1;

/// A translation, Foxglove's `foxglove.Vector3`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Vector3Record {
    /// m.
    pub x: f64,
    /// m.
    pub y: f64,
    /// m.
    pub z: f64,
}

/// A rotation, Foxglove's `foxglove.Quaternion`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct QuaternionRecord {
    /// Vector part x.
    pub x: f64,
    /// Vector part y.
    pub y: f64,
    /// Vector part z.
    pub z: f64,
    /// Scalar part.
    pub w: f64,
}

/// One transform, Foxglove's `foxglove.FrameTransform`: where `child_frame_id` is in `parent_frame_id`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrameTransform {
    /// When, station clock.
    pub timestamp: FoxgloveTime,
    /// The parent frame.
    pub parent_frame_id: &'static str,
    /// The child frame.
    pub child_frame_id: &'static str,
    /// The child's origin in the parent.
    pub translation: Vector3Record,
    /// The child's axes in the parent.
    pub rotation: QuaternionRecord,
}

impl FrameTransform {
    fn new(unix_ns: u64, parent: &'static str, child: &'static str, pose: &Pose) -> Self {
        let (t, r) = (pose.translation, pose.rotation);
        FrameTransform {
            timestamp: FoxgloveTime::from_unix_ns(unix_ns),
            parent_frame_id: parent,
            child_frame_id: child,
            translation: Vector3Record {
                x: t.x,
                y: t.y,
                z: t.z,
            },
            rotation: QuaternionRecord {
                x: r.x,
                y: r.y,
                z: r.z,
                w: r.w,
            },
        }
    }

    fn is_finite(&self) -> bool {
        let (t, r) = (self.translation, self.rotation);
        [t.x, t.y, t.z, r.x, r.y, r.z, r.w]
            .iter()
            .all(|value| value.is_finite())
    }
}

/// Foxglove's `foxglove.FrameTransforms`: several transforms at once.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct FrameTransforms {
    /// The transforms.
    pub transforms: Vec<FrameTransform>,
}

/// A ROS `std_msgs/Header` without the sequence: the time and the frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HeaderRecord {
    /// When, station clock.
    pub stamp: FoxgloveTime,
    /// The frame the values are in (the torso).
    pub frame_id: &'static str,
}

/// Joint states in ROS `sensor_msgs/JointState` form, every joint of the logs in LoLA order.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct JointStatesRecord {
    /// Time and frame.
    pub header: HeaderRecord,
    /// The joints' names ([`protocol::JointId::name`]).
    pub name: &'static [&'static str; protocol::JOINT_COUNT],
    /// Measured positions, rad (hands: 0 closed .. 1 open).
    pub position: [f32; protocol::JOINT_COUNT],
    /// Measured velocities from consecutive frames, rad/s (0 on the first frame).
    pub velocity: [f32; protocol::JOINT_COUNT],
    /// Empty: LoLA reports currents, not torques (they are on `/robot/sensors`).
    pub effort: [f32; 0],
}

/// The robot's URDF on `/robot_description`, in ROS `std_msgs/String` form.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RobotDescription {
    /// The URDF text.
    pub data: String,
}

impl RobotDescription {
    /// The NAO's URDF ([`nao::urdf::urdf`]).
    pub fn nao() -> Self {
        RobotDescription {
            data: nao::urdf::urdf(),
        }
    }

    /// The URDF as a file attached to the log, for tools that do not read topics.
    pub fn as_loaded_file(&self) -> logs::LoadedFile {
        logs::LoadedFile {
            kind: "robot_description".to_owned(),
            name: "nao.urdf".to_owned(),
            media_type: "application/xml".to_owned(),
            bytes: self.data.as_bytes().to_vec(),
        }
    }
}

/// The NAO's transforms and joint states, refilled in place from each sensor frame.
#[derive(Debug, Clone)]
pub struct BodyFrames {
    every: u32,
    frames_seen: u64,
    yaw: f64,
    previous: Option<(u64, [f32; protocol::JOINT_COUNT])>,
    transforms: FrameTransforms,
    truth: FrameTransforms,
    joint_states: JointStatesRecord,
}

impl Default for BodyFrames {
    fn default() -> Self {
        BodyFrames::every(DEFAULT_EVERY)
    }
}

impl BodyFrames {
    /// Record every `every`-th frame (1: all of them).
    pub fn every(every: u32) -> Self {
        BodyFrames {
            every: every.max(1),
            frames_seen: 0,
            yaw: 0.0,
            previous: None,
            transforms: FrameTransforms {
                transforms: Vec::with_capacity(JOINT_COUNT + 1),
            },
            truth: FrameTransforms {
                transforms: Vec::with_capacity(1),
            },
            joint_states: JointStatesRecord {
                header: HeaderRecord {
                    stamp: FoxgloveTime { sec: 0, nsec: 0 },
                    frame_id: nao::urdf::ROOT_LINK,
                },
                name: &JOINT_NAMES,
                position: [0.0; protocol::JOINT_COUNT],
                velocity: [0.0; protocol::JOINT_COUNT],
                effort: [],
            },
        }
    }

    /// Take in `frame` (received at `unix_ns`) and the simulator's `truth`, if any. Returns whether this
    /// frame is one to record and every value is finite; then [`BodyFrames::transforms`],
    /// [`BodyFrames::joint_states`] and [`BodyFrames::truth`] describe it.
    pub fn update(&mut self, frame: &SensorFrame, truth: Option<&sim::GroundTruth>, unix_ns: u64) -> bool {
        let positions = frame.position.to_lola_array();
        let step_s = self
            .previous
            .map(|(time, _)| frame.robot_time_ns.saturating_sub(time) as f64 * 1e-9);
        self.integrate_yaw(frame, step_s);
        let previous = self.previous.replace((frame.robot_time_ns, positions));
        self.frames_seen += 1;
        if !(self.frames_seen - 1).is_multiple_of(u64::from(self.every)) {
            return false;
        }
        self.fill_joint_states(unix_ns, &positions, previous, step_s);
        self.fill_transforms(frame, unix_ns);
        self.truth.transforms.clear();
        if let Some(truth) = truth {
            let torso = truth.torso;
            let pose = Pose {
                translation: nao::Position::new(torso.position[0], torso.position[1], torso.position[2]),
                rotation: Quaternion::from_roll_pitch_yaw(torso.roll, torso.pitch, torso.yaw),
            };
            self.truth.transforms.push(FrameTransform::new(
                unix_ns,
                SIM_WORLD_FRAME,
                TRUE_TORSO_FRAME,
                &pose,
            ));
        }
        let finite =
            |transforms: &FrameTransforms| transforms.transforms.iter().all(FrameTransform::is_finite);
        finite(&self.transforms)
            && finite(&self.truth)
            && self.joint_states.position.iter().all(|value| value.is_finite())
            && self.joint_states.velocity.iter().all(|value| value.is_finite())
    }

    /// The measured tree: `odom` → `torso`, then every joint.
    pub fn transforms(&self) -> &FrameTransforms {
        &self.transforms
    }

    /// The simulator's true torso pose, if there is one (check with [`BodyFrames::has_truth`]).
    pub fn truth(&self) -> &FrameTransforms {
        &self.truth
    }

    /// Whether the last recorded frame came with the simulator's truth.
    pub fn has_truth(&self) -> bool {
        !self.truth.transforms.is_empty()
    }

    /// The joint states of the last recorded frame.
    pub fn joint_states(&self) -> &JointStatesRecord {
        &self.joint_states
    }

    /// The integrated yaw so far, rad.
    pub fn yaw(&self) -> f64 {
        self.yaw
    }

    fn integrate_yaw(&mut self, frame: &SensorFrame, step_s: Option<f64>) {
        let Some(step) = step_s.filter(|step| *step > 0.0 && *step <= MAX_YAW_STEP_S) else {
            return;
        };
        let (roll, pitch) = (
            f64::from(frame.imu.angles.roll),
            f64::from(frame.imu.angles.pitch),
        );
        let (gyro_y, gyro_z) = (f64::from(frame.imu.gyroscope.y), f64::from(frame.imu.gyroscope.z));
        // The world-vertical part of the body rates (Z-Y-X Euler angles).
        let rate = (gyro_y * roll.sin() + gyro_z * roll.cos()) / pitch.cos();
        if rate.is_finite() && pitch.cos().abs() > 1e-3 {
            self.yaw = (self.yaw + rate * step).rem_euclid(std::f64::consts::TAU);
        }
    }

    fn fill_joint_states(
        &mut self,
        unix_ns: u64,
        positions: &[f32; protocol::JOINT_COUNT],
        previous: Option<(u64, [f32; protocol::JOINT_COUNT])>,
        step_s: Option<f64>,
    ) {
        let states = &mut self.joint_states;
        states.header.stamp = FoxgloveTime::from_unix_ns(unix_ns);
        states.position = *positions;
        states.velocity = [0.0; protocol::JOINT_COUNT];
        if let (Some((_, before)), Some(step)) = (previous, step_s.filter(|step| *step > 0.0)) {
            for ((velocity, now), before) in states.velocity.iter_mut().zip(positions).zip(before) {
                *velocity = ((f64::from(*now) - f64::from(before)) / step) as f32;
            }
        }
    }

    fn fill_transforms(&mut self, frame: &SensorFrame, unix_ns: u64) {
        let angles = frame.imu.angles;
        let orientation =
            Quaternion::from_roll_pitch_yaw(f64::from(angles.roll), f64::from(angles.pitch), self.yaw);
        let links = nao::urdf::link_poses(&frame.position);
        let lowest_sole = ["l_sole", "r_sole"]
            .iter()
            .filter_map(|sole| links.iter().find(|(name, _)| name == sole))
            .map(|(_, pose)| orientation.rotate(pose.translation).z)
            .fold(f64::INFINITY, f64::min);
        let height = if lowest_sole.is_finite() {
            -lowest_sole
        } else {
            0.0
        };
        let torso = Pose {
            translation: nao::Position::new(0.0, 0.0, height),
            rotation: orientation,
        };
        let transforms = &mut self.transforms.transforms;
        transforms.clear();
        transforms.push(FrameTransform::new(
            unix_ns,
            ODOM_FRAME,
            nao::urdf::ROOT_LINK,
            &torso,
        ));
        let values = frame.position.to_lola_array();
        for joint in &JOINTS {
            let angle = joint
                .driver()
                .map_or(0.0, |id| f64::from(values[id.lola_index()]));
            transforms.push(FrameTransform::new(
                unix_ns,
                joint.parent,
                joint.child,
                &joint.pose(angle),
            ));
        }
    }
}

fn time_schema(description: &str) -> serde_json::Value {
    serde_json::json!({
        "type": "object",
        "title": "time",
        "properties": {
            "sec": {"type": "integer", "minimum": 0},
            "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}
        },
        "description": description
    })
}

/// The JSON schema of one `foxglove.FrameTransform`, as in foxglove/schemas (`FrameTransforms.json`).
fn frame_transform_schema() -> serde_json::Value {
    let number = |description: &str| serde_json::json!({"type": "number", "description": description});
    serde_json::json!({
        "title": "foxglove.FrameTransform",
        "description": "A transform between two reference frames in 3D space",
        "type": "object",
        "properties": {
            "timestamp": time_schema("Timestamp of transform"),
            "parent_frame_id": {"type": "string", "description": "Name of the parent frame"},
            "child_frame_id": {"type": "string", "description": "Name of the child frame"},
            "translation": {
                "title": "foxglove.Vector3",
                "description": "Translation component of the transform",
                "type": "object",
                "properties": {
                    "x": number("x coordinate length"),
                    "y": number("y coordinate length"),
                    "z": number("z coordinate length")
                }
            },
            "rotation": {
                "title": "foxglove.Quaternion",
                "description": "Rotation component of the transform",
                "type": "object",
                "properties": {
                    "x": number("x value"),
                    "y": number("y value"),
                    "z": number("z value"),
                    "w": number("w value")
                }
            }
        }
    })
}

impl JsonSchema for FrameTransforms {
    fn schema_name() -> Cow<'static, str> {
        Cow::Borrowed("foxglove.FrameTransforms")
    }

    // Foxglove's 3-D panel recognises the schema by this name and these fields; deriving would name it after
    // the Rust type.
    fn json_schema(_generator: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "title": "foxglove.FrameTransforms",
            "description": "An array of FrameTransform messages",
            "type": "object",
            "properties": {
                "transforms": {
                    "type": "array",
                    "items": frame_transform_schema(),
                    "description": "Array of transforms"
                }
            }
        })
    }
}

impl JsonSchema for JointStatesRecord {
    fn schema_name() -> Cow<'static, str> {
        Cow::Borrowed("sensor_msgs/JointState")
    }

    // ROS's JointState by name, which Foxglove's URDF layer subscribes to; JSON-encoded with this schema.
    fn json_schema(_generator: &mut SchemaGenerator) -> Schema {
        let numbers = |description: &str| serde_json::json!({"type": "array", "items": {"type": "number"}, "description": description});
        json_schema!({
            "title": "sensor_msgs/JointState",
            "description": "Measured joint states of the NAO, joints in LoLA order",
            "type": "object",
            "properties": {
                "header": {
                    "type": "object",
                    "properties": {
                        "stamp": time_schema("When the sensor frame was received"),
                        "frame_id": {"type": "string"}
                    },
                    "required": ["stamp", "frame_id"]
                },
                "name": {"type": "array", "items": {"type": "string"}, "description": "Joint names"},
                "position": numbers("Positions, rad (hands: open fraction 0..1)"),
                "velocity": numbers("Velocities, rad/s"),
                "effort": numbers("Not measured: empty")
            },
            "required": ["header", "name", "position", "velocity", "effort"]
        })
    }
}

impl JsonSchema for RobotDescription {
    fn schema_name() -> Cow<'static, str> {
        Cow::Borrowed("std_msgs/String")
    }

    // The form Foxglove's URDF layer reads on /robot_description: a string field `data`.
    fn json_schema(_generator: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "title": "std_msgs/String",
            "description": "The robot's URDF",
            "type": "object",
            "properties": {"data": {"type": "string", "description": "URDF (XML)"}},
            "required": ["data"]
        })
    }
}

#[cfg(test)]
mod tests;
