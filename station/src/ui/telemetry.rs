//! What the screen shows about the station's decisions: the terrain estimate with its per-phase strip,
//! and the gait (active program, database entry, phase, recent switches and why they happened).

use std::time::Duration;

use protocol::{GaitTag, ProgramKind, WalkPhase};

use super::ring::Ring;

/// How many per-phase decisions the strip keeps: three periods of 32 phases.
pub const PHASE_STRIP_CAPACITY: usize = 96;

/// How many gait switches are kept for display.
pub const GAIT_SWITCH_CAPACITY: usize = 8;

/// The terrain classes the classifier tells apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[allow(missing_docs)]
pub enum TerrainClass {
    #[default]
    Flat,
    Uphill,
    Downhill,
}

impl TerrainClass {
    /// The three classes.
    pub const ALL: [TerrainClass; 3] = [TerrainClass::Flat, TerrainClass::Uphill, TerrainClass::Downhill];

    /// A word for the operator.
    pub fn label(self) -> &'static str {
        match self {
            TerrainClass::Flat => "flat",
            TerrainClass::Uphill => "uphill",
            TerrainClass::Downhill => "downhill",
        }
    }

    /// One letter, for the per-phase strip.
    pub fn letter(self) -> char {
        match self {
            TerrainClass::Flat => 'F',
            TerrainClass::Uphill => 'U',
            TerrainClass::Downhill => 'D',
        }
    }

    /// The next class, wrapping around (how `t` walks through terrains in the simulator).
    pub fn next(self) -> TerrainClass {
        match self {
            TerrainClass::Flat => TerrainClass::Uphill,
            TerrainClass::Uphill => TerrainClass::Downhill,
            TerrainClass::Downhill => TerrainClass::Flat,
        }
    }
}

/// The classifier's current belief.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TerrainEstimate {
    /// The most likely class.
    pub class: TerrainClass,
    /// Its probability, 0..1.
    pub confidence: f32,
}

/// One phase's decision, with the simulator's ground truth when there is one.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PhaseDecision {
    /// What the classifier decided for this phase.
    pub estimate: TerrainClass,
    /// What the terrain really was (simulator only).
    pub ground_truth: Option<TerrainClass>,
}

/// Terrain recognition as the screen shows it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TerrainStatus {
    /// The current estimate, once the classifier has one.
    pub estimate: Option<TerrainEstimate>,
    /// The terrain under the robot (simulator only).
    pub ground_truth: Option<TerrainClass>,
    /// Recent per-phase decisions, oldest first.
    pub phases: Ring<PhaseDecision, PHASE_STRIP_CAPACITY>,
    /// The operator's label for the ground, in force since the operator gave it.
    pub operator_label: Option<TerrainClass>,
    /// Why there is no estimate: recognition is off (no model for this gait's timing, a model that does
    /// not fit the walk).
    pub unavailable: Option<String>,
    /// Whether recognition reads the IMU through the robot's calibration (`None`: not known, as in
    /// review mode).
    pub imu_calibrated: Option<bool>,
}

/// How the active gait is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GaitSelection {
    /// From the terrain estimate, with hysteresis.
    #[default]
    Automatic,
    /// Fixed by the operator.
    Forced(GaitTag),
}

/// Why a gait switch happened.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum SwitchReason {
    /// The operator forced it.
    #[default]
    Operator,
    /// The terrain estimate changed and held long enough.
    Terrain {
        /// The estimate that triggered it.
        estimate: TerrainClass,
        /// Its confidence, 0..1.
        confidence: f32,
    },
    /// Terrain recognition chose it, and the deciding phase is not known.
    Automatic,
}

/// One gait switch.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct GaitSwitch {
    /// Session time of the switch.
    pub at: Duration,
    /// The gait before.
    pub from: GaitTag,
    /// The gait after.
    pub to: GaitTag,
    /// Why.
    pub reason: SwitchReason,
}

/// The gait as the screen shows it. The program kind is not here: the view shows the agent's own report
/// ([`protocol::AgentState::program`]), which is what the robot is really doing.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GaitStatus {
    /// The gait database entry in use.
    pub entry: GaitTag,
    /// The entry's name and content hash, as loaded from the gait database.
    pub entry_detail: String,
    /// Automatic or forced.
    pub selection: GaitSelection,
    /// Where the robot is within its period.
    pub phase: Option<WalkPhase>,
    /// Recent switches, oldest first.
    pub switches: Ring<GaitSwitch, GAIT_SWITCH_CAPACITY>,
}

/// A word for a gait tag.
pub fn gait_label(tag: GaitTag) -> &'static str {
    match tag {
        GaitTag::None => "none",
        GaitTag::Flat => "flat",
        GaitTag::Uphill => "uphill",
        GaitTag::Downhill => "downhill",
        GaitTag::Custom => "custom",
    }
}

/// A word for a program kind.
pub fn program_label(program: ProgramKind) -> &'static str {
    match program {
        ProgramKind::Relaxed => "relaxed",
        ProgramKind::Stand => "stand",
        ProgramKind::Gait => "gait",
        ProgramKind::Playback => "playback",
        ProgramKind::Sit => "sit",
        ProgramKind::GetUp => "getting up",
    }
}

/// How far through the period the robot is, 0..1, or `None` when no walk runs or the phase is malformed.
pub fn period_fraction(phase: &WalkPhase) -> Option<f64> {
    if phase.phase_count == 0 || !phase.fraction.is_finite() {
        return None;
    }
    let position = f64::from(phase.index) + f64::from(phase.fraction.clamp(0.0, 1.0));
    Some((position / f64::from(phase.phase_count)).clamp(0.0, 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn period_fraction_combines_index_and_fraction() {
        let phase = WalkPhase {
            cycle: 3,
            index: 8,
            phase_count: 32,
            fraction: 0.5,
        };
        assert_eq!(period_fraction(&phase), Some(8.5 / 32.0));
        let broken = WalkPhase {
            phase_count: 0,
            ..phase
        };
        assert_eq!(period_fraction(&broken), None);
        let nan = WalkPhase {
            fraction: f32::NAN,
            ..phase
        };
        assert_eq!(period_fraction(&nan), None);
    }

    #[test]
    fn terrain_cycles_through_three_classes() {
        assert_eq!(TerrainClass::Downhill.next(), TerrainClass::Flat);
        let letters: String = TerrainClass::ALL.iter().map(|c| c.letter()).collect();
        assert_eq!(letters, "FUD");
    }
}
