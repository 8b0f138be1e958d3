//! The agent's own state as it reports it in every frame: armed or not, which program runs, and what the
//! watchdog is doing.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// Whether the agent will accept motion commands.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, JsonSchema)]
pub enum ArmState {
    /// Holding its current safe pose; motion commands are refused until `Arm`.
    #[default]
    Disarmed,
    /// Motion commands are executed.
    Armed,
    /// The emergency stop is latched. Only `Disarm` (which clears it) and `Relax` are accepted.
    EmergencyStopped,
}

/// The kind of walk program that is running (the parameters travel in `WalkProgram`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, JsonSchema)]
pub enum ProgramKind {
    /// Joints unstiffened.
    #[default]
    Relaxed,
    /// Holding the stand pose.
    Stand,
    /// The analytical cycloid gait.
    Gait,
    /// Looping a recorded walk cycle.
    Playback,
    /// Sitting down, or seated.
    Sit,
}

/// What the agent's watchdog is doing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize, JsonSchema)]
pub enum WatchdogState {
    /// Heartbeats and setpoints are fresh.
    #[default]
    Nominal,
    /// No valid setpoint for too long: walking stopped, holding a stand.
    HoldingStand,
    /// No heartbeat for too long: sitting down.
    SittingDown,
    /// Seated with stiffness removed. Only a fresh `Arm` leaves this state.
    Seated,
}

/// How hot a joint's motor is: LoLA's per-joint `Status`, the NAO firmware's own levels, which the robot
/// core holds with hysteresis (docs/agent.md, "Heat and battery").
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize, JsonSchema,
)]
pub enum HeatLevel {
    /// Status 0.
    #[default]
    Normal,
    /// Status 1: the firmware starts reducing stiffness; the operator is warned.
    Hot,
    /// Status 2: the firmware has cut stiffness by more than 30 %; the agent lowers that joint's stiffness
    /// too and refuses new walks.
    VeryHot,
    /// Status 3: the firmware sets stiffness to 0; the agent sits the robot down and relaxes it.
    Critical,
}

impl HeatLevel {
    /// The level of a LoLA joint status (any value above 3 counts as critical).
    pub fn from_status(status: u8) -> HeatLevel {
        match status {
            0 => HeatLevel::Normal,
            1 => HeatLevel::Hot,
            2 => HeatLevel::VeryHot,
            _ => HeatLevel::Critical,
        }
    }

    /// A word for the operator.
    pub fn word(self) -> &'static str {
        match self {
            HeatLevel::Normal => "normal",
            HeatLevel::Hot => "hot",
            HeatLevel::VeryHot => "very hot",
            HeatLevel::Critical => "critical",
        }
    }
}

/// The battery as the robot core judges it, with hysteresis.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default, Serialize, Deserialize, JsonSchema,
)]
pub enum BatteryLevel {
    /// Enough charge, or charging.
    #[default]
    Normal,
    /// Low: the operator is warned.
    Low,
    /// Critical: the robot sits down and relaxes, and walks are refused.
    Critical,
}

impl BatteryLevel {
    /// A word for the operator.
    pub fn word(self) -> &'static str {
        match self {
            BatteryLevel::Normal => "normal",
            BatteryLevel::Low => "low",
            BatteryLevel::Critical => "critical",
        }
    }
}

/// The agent's state as reported with every sensor frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize, JsonSchema)]
pub struct AgentState {
    /// Armed, disarmed or emergency-stopped.
    pub arm: ArmState,
    /// Active program.
    pub program: ProgramKind,
    /// Watchdog state.
    pub watchdog: WatchdogState,
    /// Whether the agent has detected a fall since the last `Arm`.
    pub fall_detected: bool,
    /// Name of the active gait database entry, as a short fixed tag (see `GaitTag`).
    pub gait: crate::program::GaitTag,
    /// Whether a correction policy is active on the agent.
    pub policy_active: bool,
    /// Joint targets clamped to limits since the agent started.
    pub clamp_count: u32,
    /// The hottest joint's level, after hysteresis.
    pub heat: HeatLevel,
    /// The battery's level, after hysteresis.
    pub battery: BatteryLevel,
}
