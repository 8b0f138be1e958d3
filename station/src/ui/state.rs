//! [`UiState`]: what the UI itself remembers between frames (open dialogs, the latched emergency stop,
//! the charted signal), and [`UiInput`], the only things that change it. Everything else on screen comes
//! from the snapshot.

use protocol::{ArmState, GaitTag};

use super::config::LoadedBindings;
use super::imu::ImuSignal;
use super::keys::{KeyBindings, KeyPress};
use super::pad_status::PadAxes;
use super::snapshot::{RobotKind, UiSnapshot};
use super::telemetry::TerrainClass;
use super::wizard::CalibrationWizard;

/// The review speeds `[` and `]` step through.
pub const REVIEW_SPEEDS: [f64; 7] = [0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0];
const REAL_TIME_SPEED_INDEX: usize = 2;

/// The parts of a snapshot that decide what a key does. The terminal loop sends one whenever a new
/// snapshot arrives, so [`super::update::update`] stays a pure function of its inputs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Observation {
    /// The agent's arm state as last reported.
    pub arm: ArmState,
    /// Simulator or real.
    pub robot: RobotKind,
    /// Whether the pad's calibrated tilt is centred.
    pub pad_centred: bool,
    /// Raw stick values, for the calibration wizard.
    pub pad_raw: PadAxes<f32>,
    /// The simulator's current terrain, so `t` can step to the next one.
    pub ground_truth: Option<TerrainClass>,
    /// Whether this is review mode (a replayed log, no robot).
    pub review: bool,
    /// The operator's terrain label in force, so the label key can step to the next one.
    pub terrain_label: Option<TerrainClass>,
    /// Whether relaxing is safe as the last frame tells: seated, lying, or relaxed already.
    pub safe_to_relax: bool,
    /// Whether the link is up and this station is read-only (another station controls the robot).
    pub read_only: bool,
    /// Whether there is a link whose control can change hands (not the in-process simulator).
    pub remote: bool,
    /// Whether the agent reports a fall not yet cleared (it clears once the re-armed robot stands).
    pub fallen: bool,
    /// Whether the torso is upright now (tilt within the robot core's fall limit), so a fallen robot
    /// may be armed again.
    pub upright: bool,
    /// Events the panel holds, so scrolling back stops at the oldest.
    pub event_count: usize,
}

impl Observation {
    /// Take the deciding parts of a snapshot.
    pub fn from_snapshot(snapshot: &UiSnapshot) -> Self {
        Observation {
            arm: snapshot.agent.arm,
            robot: snapshot.robot.kind,
            pad_centred: snapshot.pad.is_centred(),
            pad_raw: snapshot.pad.raw,
            ground_truth: snapshot.terrain.ground_truth,
            review: snapshot.review.is_some(),
            terrain_label: snapshot.terrain.operator_label,
            safe_to_relax: matches!(
                snapshot.agent.program,
                protocol::ProgramKind::Sit | protocol::ProgramKind::Relaxed
            ) || snapshot.agent.watchdog == protocol::WatchdogState::Seated
                || snapshot.agent.fall_detected,
            read_only: snapshot.link.state == super::snapshot::LinkState::ReadOnly,
            remote: snapshot.link.state != super::snapshot::LinkState::InProcess,
            fallen: snapshot.agent.fall_detected,
            upright: is_upright(snapshot),
            event_count: snapshot.events.len(),
        }
    }
}

/// Whether the last frame's torso tilt is within the robot core's fall limit (`FALL_TILT`); `false`
/// before any frame, since nothing says the robot is upright.
pub fn is_upright(snapshot: &UiSnapshot) -> bool {
    let torso = snapshot.pose.torso;
    snapshot.pose.measured
        && torso.roll.abs() <= robot::executor::FALL_TILT
        && torso.pitch.abs() <= robot::executor::FALL_TILT
}

/// Something that happened to the UI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum UiInput {
    /// A key was pressed.
    Key(KeyPress),
    /// A new snapshot was published.
    Observe(Observation),
}

/// A dialog over the panels.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum Overlay {
    /// No dialog.
    #[default]
    None,
    /// The key list.
    Help,
    /// "The pad is not centred: arm anyway?"
    ConfirmArm,
    /// "The robot is not disarmed: quit anyway?"
    ConfirmQuit,
    /// The robot stands: relax anyway? (it collapses)
    ConfirmForceRelax,
    /// Take control from another station? (disarms the robot; the other operator is told)
    ConfirmTakeControl,
    /// Release control? (disarms the robot; this station becomes read-only)
    ConfirmReleaseControl,
    /// The gamepad calibration wizard.
    Wizard(CalibrationWizard),
}

/// What the UI remembers between frames.
#[derive(Debug, Clone, PartialEq)]
pub struct UiState {
    pub(super) bindings: KeyBindings,
    pub(super) overlay: Overlay,
    pub(super) emergency_latched: bool,
    pub(super) forced_gait: Option<GaitTag>,
    pub(super) signal: ImuSignal,
    pub(super) observation: Observation,
    pub(super) notice: Option<String>,
    pub(super) speed_index: usize,
    pub(super) quit: bool,
    /// How many events the panel is scrolled back from the newest (0: it follows new events).
    pub(super) events_scroll: usize,
    /// Draw without colour (`NO_COLOR`): the symbols and words carry every state.
    pub(super) monochrome: bool,
    /// Whether the joint table replaces the pad and pose panels.
    pub(super) joint_table: bool,
}

impl UiState {
    /// A fresh UI with these bindings. A warning from loading them is shown as the first notice.
    pub fn new(bindings: impl Into<LoadedBindings>) -> Self {
        let loaded = bindings.into();
        UiState {
            bindings: loaded.bindings,
            overlay: Overlay::None,
            emergency_latched: false,
            forced_gait: None,
            signal: ImuSignal::AngleY,
            observation: Observation::default(),
            notice: loaded.warning,
            speed_index: REAL_TIME_SPEED_INDEX,
            quit: false,
            events_scroll: 0,
            monochrome: false,
            joint_table: false,
        }
    }

    /// Draw without colour from now on (or with it again).
    pub fn set_monochrome(&mut self, monochrome: bool) {
        self.monochrome = monochrome;
    }

    /// Whether the joint table replaces the pad and pose panels.
    pub fn joint_table(&self) -> bool {
        self.joint_table
    }

    /// Whether the screen is drawn without colour.
    pub fn monochrome(&self) -> bool {
        self.monochrome
    }

    /// How many events the panel is scrolled back from the newest (0: it follows new events).
    pub fn events_scroll(&self) -> usize {
        self.events_scroll
    }

    /// The bindings in force.
    pub fn bindings(&self) -> &KeyBindings {
        &self.bindings
    }

    /// The open dialog.
    pub fn overlay(&self) -> &Overlay {
        &self.overlay
    }

    /// Whether the operator pressed the emergency stop and has not disarmed since. The UI latches it
    /// itself so the banner shows at once, even before (or without) the agent's confirmation.
    pub fn emergency_latched(&self) -> bool {
        self.emergency_latched
    }

    /// The IMU signal being charted.
    pub fn signal(&self) -> ImuSignal {
        self.signal
    }

    /// The last observation.
    pub fn observation(&self) -> &Observation {
        &self.observation
    }

    /// A one-line message for the operator (refused key, config warning).
    pub fn notice(&self) -> Option<&str> {
        self.notice.as_deref()
    }

    /// The gait the operator last forced, if the selection is forced.
    pub fn forced_gait(&self) -> Option<GaitTag> {
        self.forced_gait
    }

    /// The review speed the UI last asked for.
    pub fn review_speed(&self) -> f64 {
        REVIEW_SPEEDS
            .get(self.speed_index)
            .copied()
            .unwrap_or(REVIEW_SPEEDS[REAL_TIME_SPEED_INDEX])
    }

    /// Whether the operator has quit.
    pub fn should_quit(&self) -> bool {
        self.quit
    }
}
