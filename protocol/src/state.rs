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
}
