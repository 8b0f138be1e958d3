//! The fleet board's model: one [`RobotRow`] per configured robot, the selection, and the fleet-wide
//! emergency stop with each robot's own acknowledgement. Pure: the monitor ([`super::monitor`]) fills the
//! rows, [`update`] turns a key into a [`BoardAction`], and [`super::board_view`] draws it.
//!
//! Keys (docs/fleet.md): `Space` stops every robot (the same key as the usual view's emergency stop, so
//! the reflex is the same; checked before anything else), `↑`/`↓` or `k`/`j` select, `Enter` operates the
//! selected robot in the usual view, `q` quits.

use std::time::Duration;

use protocol::{ArmState, ProgramKind};

/// The link column.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum LinkCell {
    /// Not connected yet, or again: attempts and the last failure in words.
    #[default]
    Connecting,
    /// Not connected, for this reason (the robot refuses this station, is unreachable…).
    Down(String),
    /// Frames arrive and this station controls the robot.
    Up,
    /// Frames arrive; another station controls the robot (the stop still works).
    ReadOnly,
    /// Frames arrive, but the agent speaks another protocol: telemetry only, no commands.
    TelemetryOnly,
    /// Connected, but nothing has arrived for 0.7 s.
    Lost,
}

/// The emergency stop column: where this robot's latch stands after a fleet stop.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum StopCell {
    /// No fleet stop asked.
    #[default]
    Idle,
    /// Sent; waiting for the agent's acknowledgement and a frame that shows it latched.
    Sent,
    /// The agent acknowledged and its frames show the stop latched, this long after the key.
    Latched {
        /// Key to latched, ms.
        after_ms: u64,
    },
    /// The stop could not be delivered or was refused: this robot is NOT known to be stopped.
    Failed(String),
}

/// Everything the board shows about one robot.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RobotRow {
    /// Inventory name.
    pub name: String,
    /// Agent address.
    pub address: String,
    /// Link state.
    pub link: LinkCell,
    /// Heartbeat round trip, median, ms.
    pub rtt_ms: Option<f64>,
    /// Heartbeat round trip, 99th percentile, ms.
    pub rtt_p99_ms: Option<f64>,
    /// Frame loss over the last 512 frames, %.
    pub loss_percent: Option<f64>,
    /// Battery charge, %.
    pub battery_percent: Option<f32>,
    /// The hottest joint and its temperature, °C.
    pub hottest: Option<(String, f32)>,
    /// Armed, disarmed or emergency stopped.
    pub arm: Option<ArmState>,
    /// The running program.
    pub program: Option<ProgramKind>,
    /// Whether the robot fell.
    pub fallen: bool,
    /// This robot's recording file (name only), if it records.
    pub recording: Option<String>,
    /// The agent's software.
    pub software: Option<String>,
    /// The last agent event, in words.
    pub last_event: Option<String>,
    /// The fleet stop's state on this robot.
    pub stop: StopCell,
    /// Whether the operator operates this robot in the usual view right now.
    pub operated: bool,
}

/// The board.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BoardState {
    /// One row per configured robot, in the inventory's order.
    pub rows: Vec<RobotRow>,
    /// The selected row.
    pub selected: usize,
    /// When the fleet stop was asked, since the board started.
    pub fleet_stop_at: Option<Duration>,
    /// A line for the operator (the last refusal or notice).
    pub notice: Option<String>,
}

/// A key on the board, already translated from the terminal's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoardKey {
    /// Space: stop every robot.
    StopAll,
    /// Up or `k`.
    Up,
    /// Down or `j`.
    Down,
    /// Enter: operate the selected robot.
    Operate,
    /// `q`.
    Quit,
}

/// What the runtime must do after a key.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoardAction {
    /// Nothing.
    None,
    /// Send the emergency stop to every robot.
    StopAll,
    /// Open the usual view on this row's robot.
    Operate(usize),
    /// Leave the board.
    Quit,
}

impl BoardState {
    /// A board for these robots (name, address).
    pub fn new(robots: impl IntoIterator<Item = (String, String)>) -> Self {
        BoardState {
            rows: robots
                .into_iter()
                .map(|(name, address)| RobotRow {
                    name,
                    address,
                    ..RobotRow::default()
                })
                .collect(),
            ..BoardState::default()
        }
    }

    /// Robots whose link is up (in control, read-only or telemetry only).
    pub fn connected(&self) -> usize {
        self.rows
            .iter()
            .filter(|row| {
                matches!(
                    row.link,
                    LinkCell::Up | LinkCell::ReadOnly | LinkCell::TelemetryOnly
                )
            })
            .count()
    }

    /// After a fleet stop: how many robots are confirmed latched.
    pub fn latched(&self) -> usize {
        self.rows
            .iter()
            .filter(|row| matches!(row.stop, StopCell::Latched { .. }))
            .count()
    }
}

/// Apply `key`.
pub fn update(state: &mut BoardState, key: BoardKey) -> BoardAction {
    let count = state.rows.len();
    match key {
        BoardKey::StopAll => BoardAction::StopAll,
        BoardKey::Up => {
            state.selected = state.selected.checked_sub(1).unwrap_or(count.saturating_sub(1));
            BoardAction::None
        }
        BoardKey::Down => {
            state.selected = if state.selected + 1 >= count {
                0
            } else {
                state.selected + 1
            };
            BoardAction::None
        }
        BoardKey::Operate => match state.rows.get(state.selected) {
            Some(row) if matches!(row.link, LinkCell::Up) => BoardAction::Operate(state.selected),
            Some(row) => {
                state.notice = Some(format!(
                    "{} cannot be operated now: its link is not up with this station in control",
                    row.name
                ));
                BoardAction::None
            }
            None => BoardAction::None,
        },
        BoardKey::Quit => BoardAction::Quit,
    }
}

/// Mark every row's stop as sent (the runtime calls this when it sends the fleet stop).
pub fn stop_sent(state: &mut BoardState, at: Duration) {
    state.fleet_stop_at = Some(at);
    for row in &mut state.rows {
        row.stop = StopCell::Sent;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn board() -> BoardState {
        let mut state = BoardState::new([("a".into(), "x".into()), ("b".into(), "y".into())]);
        state.rows[0].link = LinkCell::Up;
        state
    }

    #[test]
    fn selection_wraps_and_only_a_controlled_robot_is_operated() {
        let mut state = board();
        assert_eq!(update(&mut state, BoardKey::Up), BoardAction::None);
        assert_eq!(state.selected, 1);
        assert_eq!(update(&mut state, BoardKey::Operate), BoardAction::None);
        assert!(
            state
                .notice
                .as_deref()
                .unwrap_or_default()
                .starts_with("b cannot be operated")
        );
        assert_eq!(update(&mut state, BoardKey::Down), BoardAction::None);
        assert_eq!(update(&mut state, BoardKey::Operate), BoardAction::Operate(0));
    }

    #[test]
    fn the_stop_key_always_stops_every_robot() {
        let mut state = board();
        state.selected = 1;
        assert_eq!(update(&mut state, BoardKey::StopAll), BoardAction::StopAll);
        stop_sent(&mut state, Duration::from_secs(1));
        assert!(state.rows.iter().all(|row| row.stop == StopCell::Sent));
        assert_eq!(state.latched(), 0);
    }
}
