//! Snapshot tests of the fleet board (ratatui `TestBackend` + insta) at 80×24 and 120×40: six robots in
//! the states a team meets (walking, a lost link, a robot that refuses this station, a hot joint, a low
//! battery, another station in control), before and after a fleet stop whose acknowledgements arrive row
//! by row; cell colours asserted where they carry meaning.

use protocol::{ArmState, ProgramKind};
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::style::Color;
use station::fleet::board::{BoardState, LinkCell, RobotRow, StopCell, stop_sent};
use station::fleet::board_view::view;

fn row(name: &str, link: LinkCell) -> RobotRow {
    RobotRow {
        name: name.into(),
        address: format!("10.0.24.{}:47800", name.trim_start_matches("nao-")),
        link,
        rtt_ms: Some(1.8),
        rtt_p99_ms: Some(4.2),
        loss_percent: Some(0.0),
        battery_percent: Some(81.0),
        hottest: Some(("LKneePitch".into(), 41.0)),
        arm: Some(ArmState::Disarmed),
        program: Some(ProgramKind::Stand),
        recording: Some(format!("2026-12-21T02-40-00_{name}_live.mcap")),
        software: Some("agent 0.1.0".into()),
        last_event: Some("agent: watchdog nominal again".into()),
        ..RobotRow::default()
    }
}

fn team() -> BoardState {
    let mut walking = row("nao-21", LinkCell::Up);
    walking.arm = Some(ArmState::Armed);
    walking.program = Some(ProgramKind::Gait);
    walking.operated = true;
    let mut lost = row("nao-22", LinkCell::Lost);
    lost.rtt_ms = Some(38.0);
    lost.loss_percent = Some(12.5);
    lost.last_event = Some("link lost".into());
    let mut refused = row(
        "nao-23",
        LinkCell::Down(
            "the robot at 10.0.24.23:47800 does not trust this station: pair it (attempt 4)".into(),
        ),
    );
    refused.rtt_ms = None;
    refused.loss_percent = None;
    refused.battery_percent = None;
    refused.hottest = None;
    refused.arm = None;
    refused.program = None;
    refused.recording = None;
    refused.software = None;
    refused.last_event = None;
    let mut hot = row("nao-24", LinkCell::Up);
    hot.hottest = Some(("RAnklePitch".into(), 78.0));
    hot.last_event = Some("agent: RAnklePitch very hot: stiffness capped, walks refused".into());
    let mut battery = row("nao-25", LinkCell::Up);
    battery.battery_percent = Some(14.0);
    battery.program = Some(ProgramKind::Sit);
    let mut other = row("nao-26", LinkCell::ReadOnly);
    other.arm = Some(ArmState::Armed);
    other.program = Some(ProgramKind::Gait);
    let mut state = BoardState {
        rows: vec![walking, lost, refused, hot, battery, other],
        ..BoardState::default()
    };
    state.selected = 2;
    state
}

fn stopped() -> BoardState {
    let mut state = team();
    stop_sent(&mut state, std::time::Duration::from_secs(12));
    for (index, row) in state.rows.iter_mut().enumerate() {
        row.stop = match index {
            1 => StopCell::Sent,
            2 => StopCell::Failed("not delivered: not connected".into()),
            _ => StopCell::Latched {
                after_ms: 3 + index as u64,
            },
        };
        if matches!(row.stop, StopCell::Latched { .. }) {
            row.arm = Some(ArmState::EmergencyStopped);
        }
    }
    state.selected = 0;
    state
}

fn draw(state: &BoardState, width: u16, height: u16) -> Terminal<TestBackend> {
    let Ok(mut terminal) = Terminal::new(TestBackend::new(width, height));
    let Ok(_) = terminal.draw(|frame| view(state, frame));
    terminal
}

fn text_row(buffer: &Buffer, y: u16) -> String {
    (0..buffer.area.width).map(|x| buffer[(x, y)].symbol()).collect()
}

fn find(buffer: &Buffer, text: &str) -> Option<(u16, u16)> {
    (0..buffer.area.height).find_map(|y| {
        let line = text_row(buffer, y);
        line.find(text)
            .map(|byte| (line[..byte].chars().count() as u16, y))
    })
}

fn background_at(buffer: &Buffer, text: &str) -> Color {
    let found = find(buffer, text);
    assert!(found.is_some(), "`{text}` is not on screen");
    let (x, y) = found.unwrap_or_default();
    buffer[(x, y)].bg
}

#[test]
fn the_team_at_120x40() {
    let terminal = draw(&team(), 120, 40);
    let buffer = terminal.backend().buffer();
    assert_eq!(background_at(buffer, "LOST"), Color::Red);
    assert_eq!(background_at(buffer, "ARMED"), Color::Yellow);
    assert_eq!(background_at(buffer, "78°C"), Color::Red, "a hot joint is red");
    assert_eq!(
        background_at(buffer, " SPACE "),
        Color::Red,
        "the stop key is always shown"
    );
    insta::assert_snapshot!(terminal.backend());
}

#[test]
fn the_team_at_80x24() {
    let terminal = draw(&team(), 80, 24);
    let buffer = terminal.backend().buffer();
    assert_eq!(background_at(buffer, "DOWN"), Color::Red);
    assert_eq!(background_at(buffer, " SPACE "), Color::Red);
    insta::assert_snapshot!(terminal.backend());
}

#[test]
fn a_fleet_stop_is_acknowledged_row_by_row_at_120x40() {
    let terminal = draw(&stopped(), 120, 40);
    let buffer = terminal.backend().buffer();
    assert_eq!(background_at(buffer, "LATCHED 3ms"), Color::Red);
    assert_eq!(
        background_at(buffer, "SENT"),
        Color::Yellow,
        "not yet acknowledged"
    );
    assert_eq!(background_at(buffer, "NOT STOPPED"), Color::Red);
    assert_eq!(background_at(buffer, " FLEET STOP: 4 of 6 latched "), Color::Red);
    insta::assert_snapshot!(terminal.backend());
}

#[test]
fn a_fleet_stop_is_acknowledged_row_by_row_at_80x24() {
    let terminal = draw(&stopped(), 80, 24);
    let buffer = terminal.backend().buffer();
    assert_eq!(background_at(buffer, "NOT STOPPED"), Color::Red);
    insta::assert_snapshot!(terminal.backend());
}
