//! [`JointReadings`]: the last sensor frame's per-joint readings (position, stiffness, current,
//! temperature and the firmware's heat status), for the joint table and the temperature alert. Kept in
//! LoLA order as plain arrays, so the snapshot stays cheap to copy.

use protocol::{HeatLevel, JOINT_COUNT, JointId, SensorFrame};

/// One frame's readings of every joint, in LoLA order ([`JointId::ALL`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointReadings {
    /// Measured angle, rad.
    pub position: [f32; JOINT_COUNT],
    /// Stiffness in force, 0..1.
    pub stiffness: [f32; JOINT_COUNT],
    /// Motor current, A.
    pub current: [f32; JOINT_COUNT],
    /// Motor temperature, °C.
    pub temperature: [f32; JOINT_COUNT],
    /// The motor board's heat status (0 normal … 3 critical), the robot core's thresholds.
    pub status: [u8; JOINT_COUNT],
}

/// One row of the joint table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointRow {
    /// Which joint.
    pub joint: JointId,
    /// Measured angle, rad.
    pub position: f32,
    /// Stiffness, 0..1.
    pub stiffness: f32,
    /// Current, A.
    pub current: f32,
    /// Temperature, °C.
    pub temperature: f32,
    /// The heat level of its status.
    pub heat: HeatLevel,
}

impl JointReadings {
    /// The readings of one frame.
    pub fn of(frame: &SensorFrame) -> JointReadings {
        JointReadings {
            position: frame.position.to_lola_array(),
            stiffness: frame.stiffness.to_lola_array(),
            current: frame.current.to_lola_array(),
            temperature: frame.temperature.to_lola_array(),
            status: frame.status.to_lola_array(),
        }
    }

    /// The highest heat level of any joint.
    pub fn hottest_level(&self) -> HeatLevel {
        self.status
            .iter()
            .map(|status| HeatLevel::from_status(*status))
            .max()
            .unwrap_or(HeatLevel::Normal)
    }

    /// Every joint's row, in LoLA order.
    pub fn rows(&self) -> impl Iterator<Item = JointRow> + '_ {
        JointId::ALL.iter().enumerate().map(|(index, joint)| JointRow {
            joint: *joint,
            position: self.position[index],
            stiffness: self.stiffness[index],
            current: self.current[index],
            temperature: self.temperature[index],
            heat: HeatLevel::from_status(self.status[index]),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_follow_lola_order_and_the_status_gives_the_level() {
        let mut frame = SensorFrame::default();
        frame.status.legs.right.knee_pitch = 1;
        frame.temperature.legs.right.knee_pitch = 71.0;
        let readings = JointReadings::of(&frame);
        assert_eq!(readings.hottest_level(), HeatLevel::Hot);
        let hot: Vec<JointRow> = readings
            .rows()
            .filter(|row| row.heat != HeatLevel::Normal)
            .collect();
        assert_eq!(hot.len(), 1);
        assert_eq!(hot[0].joint, JointId::RKneePitch);
        assert_eq!(hot[0].temperature, 71.0);
    }
}
