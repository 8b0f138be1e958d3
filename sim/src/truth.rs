//! Ground truth: what the simulator knows and no sensor reports, for evaluating controllers.

use std::time::Duration;

use rapier3d::math::{Pose, Vector};
use serde::{Deserialize, Serialize};

use crate::course::SegmentKind;
use crate::disturbance::Push;
use crate::feet::FeetTruth;

/// The torso's true pose in the world (x along the course, z up).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct TorsoPose {
    /// Torso frame origin, m.
    pub position: [f64; 3],
    /// Rotation about x, rad.
    pub roll: f64,
    /// Rotation about y, rad (positive leaning forward).
    pub pitch: f64,
    /// Heading, rad (0 = along the course): the heading drift of an open-loop walk.
    pub yaw: f64,
}

impl TorsoPose {
    /// Decompose a rapier pose (yaw, then pitch, then roll).
    pub fn from_pose(pose: &Pose) -> Self {
        let x_axis = pose.rotation * Vector::X;
        let y_axis = pose.rotation * Vector::Y;
        let z_axis = pose.rotation * Vector::Z;
        let t = pose.translation;
        TorsoPose {
            position: [f64::from(t.x), f64::from(t.y), f64::from(t.z)],
            roll: f64::from(y_axis.z.atan2(z_axis.z)),
            pitch: f64::from((-x_axis.z).clamp(-1.0, 1.0).asin()),
            yaw: f64::from(x_axis.y.atan2(x_axis.x)),
        }
    }

    /// Angle between the torso's z axis and the vertical, rad.
    pub fn tilt(&self) -> f64 {
        (self.roll.cos() * self.pitch.cos()).clamp(-1.0, 1.0).acos()
    }
}

/// The simulator's ground truth at the end of the last cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    /// Simulated time.
    pub time: Duration,
    /// Distance along the course surface from the start to the point under the torso, m.
    pub distance: f64,
    /// Index of the course segment under the torso.
    pub segment: usize,
    /// Its kind.
    pub segment_kind: SegmentKind,
    /// Signed ground slope under the torso, rad (positive rising ahead).
    pub slope: f64,
    /// Torso origin above the ground under it, m.
    pub torso_height: f64,
    /// True torso pose.
    pub torso: TorsoPose,
    /// The whole robot's centre of mass in the world, m.
    pub centre_of_mass: [f64; 3],
    /// Whether the robot has fallen (latched until reset).
    pub fallen: bool,
    /// How many random pushes have started.
    pub pushes: u32,
    /// The latest random push that started.
    pub last_push: Option<Push>,
    /// Where the feet are and which touch the ground (logs from before it read as both at the start).
    #[serde(default)]
    pub feet: FeetTruth,
}
