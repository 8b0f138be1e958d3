//! Driving the walk from the station: the keys' directions ([`DriveKey`]), the speed-limit steps, and
//! [`DriveStatus`], the commanded-velocity readout the runtime publishes. The decisions (how long a key
//! counts as held, the sticks' dead zone, the deadman and emergency-stop gating) are the runtime's
//! (`station::runtime::drive`); the UI only turns key presses into actions and draws the readout.

use protocol::WalkVelocity;

/// One direction a drive key asks for while it is held.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum DriveKey {
    /// Walk forward.
    Forward,
    /// Walk backward.
    Backward,
    /// Turn left (counter-clockwise seen from above).
    TurnLeft,
    /// Turn right.
    TurnRight,
    /// Step to the robot's left.
    SidestepLeft,
    /// Step to the robot's right.
    SidestepRight,
}

impl DriveKey {
    /// Every direction, in the order the help lists them.
    pub const ALL: [DriveKey; 6] = [
        DriveKey::Forward,
        DriveKey::Backward,
        DriveKey::TurnLeft,
        DriveKey::TurnRight,
        DriveKey::SidestepLeft,
        DriveKey::SidestepRight,
    ];

    /// The direction in words, for the events panel.
    pub fn label(self) -> &'static str {
        match self {
            DriveKey::Forward => "forward",
            DriveKey::Backward => "backward",
            DriveKey::TurnLeft => "turn left",
            DriveKey::TurnRight => "turn right",
            DriveKey::SidestepLeft => "step left",
            DriveKey::SidestepRight => "step right",
        }
    }
}

/// Raise or lower the operator's speed limit by one step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SpeedLimitStep {
    /// One step faster (up to the agent's own limits).
    Up,
    /// One step slower.
    Down,
}

/// What is driving the walk request now.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DriveSource {
    /// Nothing: the request is zero (after a release) or was never sent (the walk cruises straight
    /// ahead at the gait's own speed).
    #[default]
    Idle,
    /// Drive keys held.
    Keys,
    /// The pad's sticks, with the drive button held.
    Pad,
    /// The emergency stop is latched: nothing drives until the operator disarms.
    Stopped,
}

/// The speed limit a session starts with, percent of the agent's limits.
pub const DEFAULT_LIMIT_PERCENT: u8 = 50;

/// The commanded-velocity readout: what the operator commands, what the station sends, what the robot
/// measures.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveStatus {
    /// The request the operator's keys or sticks make now, after the speed limit (`None`: no request has
    /// been made since the walk started, so it cruises straight ahead).
    pub commanded: Option<WalkVelocity>,
    /// Whether the station sends it to the robot (only while walking).
    pub sending: bool,
    /// What is driving.
    pub source: DriveSource,
    /// The operator's speed limit, percent of the agent's limits (`protocol::WALK_VELOCITY_LIMITS`).
    pub limit_percent: u8,
    /// The turn rate the robot measures (gyroscope yaw rate, mean over about a second), rad/s.
    pub measured_turn_rad_s: Option<f32>,
}

impl Default for DriveStatus {
    fn default() -> Self {
        DriveStatus {
            commanded: None,
            sending: false,
            source: DriveSource::Idle,
            limit_percent: DEFAULT_LIMIT_PERCENT,
            measured_turn_rad_s: None,
        }
    }
}

impl DriveStatus {
    /// Whether the operator's keys or sticks drive the walk now.
    pub fn driving(&self) -> bool {
        matches!(self.source, DriveSource::Keys | DriveSource::Pad)
    }

    /// The command as the header shows it: `↑+0.05 ←+0.00 m/s ⟲+14°/s` (forward, to the left, turning
    /// left), `drive: cruise` before anyone drove, with `not walking` or `STOPPED` when it is not sent.
    pub fn command_text(&self) -> String {
        let Some(command) = self.commanded else {
            return "drive: cruise".to_owned();
        };
        let state = match (self.source, self.sending) {
            (DriveSource::Stopped, _) => " STOPPED",
            (_, false) => " not walking",
            _ => "",
        };
        format!(
            "↑{:+.2} ←{:+.2} m/s ⟲{:+.0}°/s{state}",
            signed_zero_free(command.forward),
            signed_zero_free(command.left),
            signed_zero_free(command.turn.to_degrees()),
        )
    }

    /// The measured turn rate: `gyro ⟲+12°/s` (`None` before any frame).
    pub fn measured_text(&self) -> Option<String> {
        self.measured_turn_rad_s
            .map(|turn| format!("gyro ⟲{:+.0}°/s", signed_zero_free(turn.to_degrees())))
    }

    /// The speed limit: `limit 50%`.
    pub fn limit_text(&self) -> String {
        format!("limit {}%", self.limit_percent)
    }
}

/// `value`, except that anything that rounds to zero at two decimals is +0, so the readout never shows
/// `-0.00`.
fn signed_zero_free(value: f32) -> f32 {
    if value.abs() < 0.005 { 0.0 } else { value }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_readout_names_the_command_the_measure_and_the_limit() {
        let status = DriveStatus {
            commanded: Some(WalkVelocity {
                forward: 0.05,
                left: -0.001,
                turn: 0.25,
            }),
            sending: true,
            source: DriveSource::Keys,
            limit_percent: 50,
            measured_turn_rad_s: Some(0.2),
        };
        assert!(status.driving());
        assert_eq!(status.command_text(), "↑+0.05 ←+0.00 m/s ⟲+14°/s");
        assert_eq!(status.measured_text().as_deref(), Some("gyro ⟲+11°/s"));
        assert_eq!(status.limit_text(), "limit 50%");
        let idle = DriveStatus::default();
        assert_eq!(idle.command_text(), "drive: cruise");
        assert_eq!(idle.limit_text(), "limit 50%");
        assert_eq!(idle.measured_text(), None);
        let stopped = DriveStatus {
            commanded: Some(WalkVelocity::ZERO),
            source: DriveSource::Stopped,
            ..status
        };
        assert!(!stopped.driving());
        assert_eq!(stopped.command_text(), "↑+0.00 ←+0.00 m/s ⟲+0°/s STOPPED");
        let standing = DriveStatus {
            sending: false,
            ..status
        };
        assert!(standing.command_text().ends_with("not walking"));
    }
}
