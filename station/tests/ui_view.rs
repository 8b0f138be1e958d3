//! Snapshot tests of the whole screen (ratatui `TestBackend` + insta) for the states the operator must
//! read at a glance, with cell styles asserted wherever colour carries meaning.

use protocol::ArmState;
use ratatui::Terminal;
use ratatui::backend::TestBackend;
use ratatui::buffer::Buffer;
use ratatui::style::Color;
use station::ui::fixtures::{link_lost_snapshot, review_snapshot, walking_snapshot};
use station::ui::keys::Key;
use station::ui::pad_status::PadAxes;
use station::ui::{KeyBindings, KeyPress, Observation, UiInput, UiSnapshot, UiState, update, view};

fn observed(snapshot: &UiSnapshot) -> UiState {
    let mut state = UiState::new(KeyBindings::default());
    update(&mut state, UiInput::Observe(Observation::from_snapshot(snapshot)));
    state
}

fn draw(state: &UiState, snapshot: &UiSnapshot, width: u16, height: u16) -> Terminal<TestBackend> {
    let Ok(mut terminal) = Terminal::new(TestBackend::new(width, height));
    let Ok(_) = terminal.draw(|frame| view(state, snapshot, frame));
    terminal
}

fn row(buffer: &Buffer, y: u16) -> String {
    (0..buffer.area.width).map(|x| buffer[(x, y)].symbol()).collect()
}

/// The cell where `text` starts, searching row by row.
fn find(buffer: &Buffer, text: &str) -> Option<(u16, u16)> {
    (0..buffer.area.height).find_map(|y| {
        let line = row(buffer, y);
        line.find(text)
            .map(|byte| (line[..byte].chars().count() as u16, y))
    })
}

fn background_at(buffer: &Buffer, text: &str) -> Color {
    let found = find(buffer, text);
    assert!(found.is_some(), "`{text}` not on screen");
    let (x, y) = found.unwrap_or_default();
    buffer[(x, y)].bg
}

#[test]
fn normal_walking_120x40() {
    let snapshot = walking_snapshot();
    let terminal = draw(&observed(&snapshot), &snapshot, 120, 40);
    let buffer = terminal.backend().buffer();
    assert_eq!(background_at(buffer, "ARMED"), Color::Yellow);
    assert_eq!(background_at(buffer, "LINK OK"), Color::Green);
    assert_eq!(background_at(buffer, "REC"), Color::Red);
    insta::assert_snapshot!(terminal.backend());
}

#[test]
fn normal_walking_80x24() {
    let snapshot = walking_snapshot();
    let terminal = draw(&observed(&snapshot), &snapshot, 80, 24);
    for text in [
        "ARMED", "LINK OK", "IMU AngY", "Terrain", "Gait", "Pad", "Pose", "Events", "STOP",
    ] {
        assert!(
            find(terminal.backend().buffer(), text).is_some(),
            "`{text}` missing at 80×24"
        );
    }
    insta::assert_snapshot!(terminal.backend());
}

#[test]
fn disarmed_is_green_and_in_words() {
    let mut snapshot = walking_snapshot();
    snapshot.agent.arm = ArmState::Disarmed;
    let terminal = draw(&observed(&snapshot), &snapshot, 80, 24);
    let buffer = terminal.backend().buffer();
    assert_eq!(background_at(buffer, "DISARMED"), Color::Green);
    assert!(
        find(buffer, " a ").is_some(),
        "the arm key is hinted when disarmed"
    );
}

#[test]
fn link_lost() {
    let snapshot = link_lost_snapshot();
    let terminal = draw(&observed(&snapshot), &snapshot, 80, 24);
    let buffer = terminal.backend().buffer();
    assert_eq!(background_at(buffer, "LINK LOST "), Color::Red);
    let banner = row(buffer, 2);
    assert!(
        banner.contains("LINK LOST 4.2 s: the robot stands, then sits"),
        "{banner}"
    );
    assert_eq!(buffer[(79, 2)].bg, Color::Red, "the banner spans the width");
    insta::assert_snapshot!(terminal.backend());
}

#[test]
fn emergency_stop_banner_is_red_from_the_key_press_on() {
    let snapshot = walking_snapshot();
    let mut state = observed(&snapshot);
    update(&mut state, UiInput::Key(KeyPress::char(' ')));
    // Before the agent confirms: already red, and says it is waiting.
    let terminal = draw(&state, &snapshot, 80, 24);
    let buffer = terminal.backend().buffer();
    assert!(row(buffer, 2).contains("EMERGENCY STOP sent, waiting for the robot"));
    assert_eq!(buffer[(0, 2)].bg, Color::Red);
    assert_eq!(buffer[(0, 2)].fg, Color::White);

    let mut confirmed = snapshot.clone();
    confirmed.agent.arm = ArmState::EmergencyStopped;
    let terminal = draw(&state, &confirmed, 80, 24);
    let buffer = terminal.backend().buffer();
    assert!(row(buffer, 2).contains("latched on the robot: press d to disarm"));
    assert_eq!(background_at(buffer, "EMERGENCY STOP"), Color::Red);
    assert!(
        find(buffer, "disarm (clears stop)").is_some(),
        "the hint bar offers the way out"
    );
    assert!(find(buffer, " w ").is_none(), "walk is not hinted while stopped");
    insta::assert_snapshot!(terminal.backend());
}

#[test]
fn calibration_wizard() {
    let snapshot = walking_snapshot();
    let mut state = observed(&snapshot);
    update(&mut state, UiInput::Key(KeyPress::char('c')));
    let raw = |value: f32| {
        UiInput::Observe(Observation {
            pad_raw: PadAxes {
                left_x: value,
                left_y: value,
                right_x: value,
                right_y: value,
            },
            ..Observation::from_snapshot(&snapshot)
        })
    };
    update(&mut state, raw(0.02));
    update(&mut state, raw(0.0));
    update(&mut state, UiInput::Key(KeyPress::plain(Key::Enter)));
    update(&mut state, raw(-0.95));
    update(&mut state, raw(0.1));
    update(&mut state, UiInput::Key(KeyPress::plain(Key::Enter)));
    let terminal = draw(&state, &snapshot, 80, 24);
    let buffer = terminal.backend().buffer();
    assert!(find(buffer, "Gamepad calibration").is_some());
    assert!(find(buffer, "move the stick fully to both ends first").is_some());
    assert_eq!(
        background_at(buffer, " range "),
        Color::Cyan,
        "the current step is highlighted"
    );
    insta::assert_snapshot!(terminal.backend());
}

#[test]
fn too_small() {
    let snapshot = walking_snapshot();
    let state = observed(&snapshot);
    for (width, height) in [(79, 24), (80, 23), (20, 5)] {
        let terminal = draw(&state, &snapshot, width, height);
        assert!(
            find(terminal.backend().buffer(), "terminal too small").is_some(),
            "{width}×{height}"
        );
    }
    let terminal = draw(&state, &snapshot, 60, 20);
    insta::assert_snapshot!(terminal.backend());
}

#[test]
fn review_mode() {
    let snapshot = review_snapshot();
    let terminal = draw(&observed(&snapshot), &snapshot, 120, 40);
    let buffer = terminal.backend().buffer();
    assert!(find(buffer, "‖ paused 2×").is_some());
    assert!(find(buffer, "play/pause").is_some());
    assert!(find(buffer, "STOP").is_none(), "no robot to stop in review");
    let (x, y) = find(buffer, "F").filter(|(_, y)| *y > 3).unwrap_or_default();
    assert!(y > 0 && buffer[(x, y)].fg == Color::Red, "the fall mark is red");
    // Review cannot be taken for live: a REVIEW badge on a magenta header, and the recorded states in
    // words, never the live ARMED / LINK OK badges.
    assert_eq!(find(buffer, "REVIEW"), Some((1, 0)));
    assert_eq!(
        background_at(buffer, "recorded log, no robot connected"),
        Color::Magenta
    );
    for y in 0..2 {
        let line = row(buffer, y);
        assert!(!line.contains("ARMED") && !line.contains("LINK OK"), "{line}");
    }
    insta::assert_snapshot!(terminal.backend());
}

#[test]
fn review_mode_fits_80x24() {
    let snapshot = review_snapshot();
    let terminal = draw(&observed(&snapshot), &snapshot, 80, 24);
    assert!(find(terminal.backend().buffer(), "Review").is_some());
    assert!(find(terminal.backend().buffer(), "Events").is_some());
    assert!(find(terminal.backend().buffer(), "REVIEW").is_some());
}

#[test]
fn help_and_quit_confirmation() {
    let snapshot = walking_snapshot();
    let mut state = observed(&snapshot);
    update(&mut state, UiInput::Key(KeyPress::char('?')));
    let terminal = draw(&state, &snapshot, 120, 40);
    assert!(find(terminal.backend().buffer(), "EMERGENCY STOP: latches").is_some());
    update(&mut state, UiInput::Key(KeyPress::char('?')));
    update(&mut state, UiInput::Key(KeyPress::char('q')));
    let terminal = draw(&state, &snapshot, 80, 24);
    assert!(find(terminal.backend().buffer(), "The robot is not disarmed").is_some());
    insta::assert_snapshot!(terminal.backend());
}

#[test]
fn the_help_fits_80x24_with_the_drive_keys() {
    let snapshot = walking_snapshot();
    let mut state = observed(&snapshot);
    update(&mut state, UiInput::Key(KeyPress::char('?')));
    let terminal = draw(&state, &snapshot, 80, 24);
    let screen = screen_text(terminal.backend().buffer());
    for line in [
        "EMERGENCY STOP: latches",
        "hold to walk forward / backward",
        "hold to turn left / right",
        "hold to step left / right",
        "raise / lower the drive speed limit",
        "quit (asks unless disarmed",
    ] {
        assert!(screen.contains(line), "{line} missing:\n{screen}");
    }
}

#[test]
fn the_header_shows_the_command_beside_the_measured_turn() {
    use station::ui::drive::{DriveSource, DriveStatus};
    let mut snapshot = walking_snapshot();
    snapshot.drive = DriveStatus {
        commanded: Some(protocol::WalkVelocity {
            forward: 0.0,
            left: 0.0,
            turn: 0.25,
        }),
        sending: true,
        source: DriveSource::Keys,
        limit_percent: 50,
        measured_turn_rad_s: Some(0.21),
    };
    let terminal = draw(&observed(&snapshot), &snapshot, 120, 40);
    let buffer = terminal.backend().buffer();
    let command = find(buffer, "↑+0.00 ←+0.00 m/s ⟲+14°/s").expect("the command at 120 columns");
    assert_eq!(buffer[command].fg, Color::Yellow, "driving is yellow");
    assert!(find(buffer, "gyro ⟲+12°/s").is_some(), "{}", screen_text(buffer));
    // At 80 columns the command stays while the operator drives; the distance goes.
    let terminal = draw(&observed(&snapshot), &snapshot, 80, 24);
    let screen = screen_text(terminal.backend().buffer());
    assert!(screen.contains("⟲+14°/s"), "{screen}");
}

#[test]
fn an_empty_snapshot_draws_without_data() {
    let snapshot = UiSnapshot::default();
    let terminal = draw(&observed(&snapshot), &snapshot, 80, 24);
    let buffer = terminal.backend().buffer();
    assert!(find(buffer, "CONNECTING").is_some());
    assert!(find(buffer, "no IMU data yet").is_some());
}

#[test]
fn the_operators_terrain_label_shows_beside_the_truth_or_in_its_place() {
    use station::ui::snapshot::RobotKind;
    use station::ui::telemetry::TerrainClass;
    let mut snapshot = walking_snapshot();
    snapshot.terrain.operator_label = Some(TerrainClass::Downhill);
    let terminal = draw(&observed(&snapshot), &snapshot, 120, 40);
    assert!(find(terminal.backend().buffer(), "✓ label downhill").is_some());

    snapshot.robot.kind = RobotKind::Real;
    snapshot.terrain.ground_truth = None;
    let terminal = draw(&observed(&snapshot), &snapshot, 120, 40);
    let buffer = terminal.backend().buffer();
    assert!(find(buffer, "label    downhill").is_some());
    assert!(find(buffer, "(real robot)").is_none());
}

#[test]
fn the_loopback_simulator_says_it_has_no_link_at_80x24() {
    let mut snapshot = walking_snapshot();
    snapshot.link.state = station::ui::snapshot::LinkState::InProcess;
    let terminal = draw(&observed(&snapshot), &snapshot, 80, 24);
    let buffer = terminal.backend().buffer();
    assert_eq!(background_at(buffer, "LOCAL SIM"), Color::Green);
    let header = row(buffer, 0);
    assert!(header.contains("✓ LOCAL SIM"), "{header}");
    assert!(header.contains("✓ watchdog nominal"), "{header}");
    assert!(header.contains("in-process"), "{header}");
    assert!(!header.contains("RTT"), "{header}");
}

#[test]
fn heat_and_battery_states_are_shown_in_colour_with_a_banner_when_they_stop_the_robot() {
    let mut snapshot = walking_snapshot();
    snapshot.agent.heat = protocol::HeatLevel::Hot;
    snapshot.agent.battery = protocol::BatteryLevel::Low;
    let terminal = draw(&observed(&snapshot), &snapshot, 120, 40);
    let buffer = terminal.backend().buffer();
    let header = row(buffer, 1);
    assert!(header.contains("LKneePitch 48°C HOT"), "{header}");
    let found = find(buffer, "LKneePitch 48°C HOT").unwrap_or_default();
    assert_eq!(buffer[found].fg, Color::Yellow);
    let battery = find(buffer, "battery ")
        .map(|(x, y)| (x + 8, y))
        .unwrap_or_default();
    assert_eq!(buffer[battery].fg, Color::Yellow, "a low battery is yellow");

    snapshot.agent.heat = protocol::HeatLevel::Critical;
    let terminal = draw(&observed(&snapshot), &snapshot, 120, 40);
    let buffer = terminal.backend().buffer();
    let found = find(buffer, "LKneePitch 48°C CRITICAL").unwrap_or_default();
    assert_eq!(buffer[found].fg, Color::Red);
    let banner = (0..buffer.area.height)
        .map(|y| row(buffer, y))
        .find(|line| line.contains("JOINT CRITICAL"));
    assert!(banner.is_some_and(|line| line.contains("sits down and relaxes")));
}

#[test]
fn a_read_only_station_says_who_controls_and_how_to_take_over_at_120x40() {
    use station::ui::snapshot::{LinkState, ShortFingerprint};
    let mut snapshot = walking_snapshot();
    snapshot.robot.kind = station::ui::snapshot::RobotKind::Real;
    snapshot.link.state = LinkState::ReadOnly;
    snapshot.link.holder = ShortFingerprint::of(&"3fa2".repeat(16));
    let mut state = observed(&snapshot);
    let terminal = draw(&state, &snapshot, 120, 40);
    let buffer = terminal.backend().buffer();
    assert_eq!(background_at(buffer, "READ-ONLY"), Color::Cyan);
    let screen: String = (0..buffer.area.height).map(|y| row(buffer, y)).collect();
    assert!(
        screen.contains("Read-only: station 3fa23fa2…3fa2 controls the robot; T takes control"),
        "{screen}"
    );
    // Arming is refused with the way out; T asks before taking control.
    assert!(update(&mut state, UiInput::Key(KeyPress::char('a'))).is_empty());
    assert!(update(&mut state, UiInput::Key(KeyPress::char('T'))).is_empty());
    let terminal = draw(&state, &snapshot, 120, 40);
    let buffer = terminal.backend().buffer();
    assert!(find(buffer, "Take control?").is_some());
    let actions = update(&mut state, UiInput::Key(KeyPress::char('y')));
    assert_eq!(actions, vec![station::ui::OperatorAction::TakeControl]);
}

#[test]
fn an_unconnected_station_says_why_and_counts_attempts_at_120x40() {
    let mut snapshot = walking_snapshot();
    snapshot.robot.kind = station::ui::snapshot::RobotKind::Real;
    snapshot.link.state = station::ui::snapshot::LinkState::Connecting;
    snapshot.link.problem = Some((
        "the robot at 10.0.0.7:47800 does not trust this station (fingerprint ab12…)".to_owned(),
        4,
    ));
    let terminal = draw(&observed(&snapshot), &snapshot, 120, 40);
    let buffer = terminal.backend().buffer();
    let screen: String = (0..buffer.area.height).map(|y| row(buffer, y)).collect();
    assert!(
        screen.contains("Not connected after 4 attempts, retrying: the robot at 10.0.0.7:47800"),
        "{screen}"
    );
}

fn screen_text(buffer: &Buffer) -> String {
    (0..buffer.area.height).map(|y| row(buffer, y) + "\n").collect()
}

#[test]
fn normal_walking_200x60() {
    let snapshot = walking_snapshot();
    let terminal = draw(&observed(&snapshot), &snapshot, 200, 60);
    let header = row(terminal.backend().buffer(), 0);
    for figure in ["RTT 3 ms/9 ms", "frame 12 ms ago", "loss 0.2%"] {
        assert!(
            header.contains(figure),
            "`{figure}` dropped at 200 columns: {header}"
        );
    }
    insta::assert_snapshot!(terminal.backend());
}

/// At 80×24 the arm, link, watchdog and recorder states show in full, with their symbols, and no line
/// on screen ends in a cut word without `…`.
#[test]
fn the_80x24_header_keeps_every_state_in_full() {
    let snapshot = walking_snapshot();
    let terminal = draw(&observed(&snapshot), &snapshot, 80, 24);
    let header = row(terminal.backend().buffer(), 0);
    for state in ["ARMED", "✓ LINK OK", "✓ watchdog nominal", "● REC 12.3 MB"] {
        assert!(header.contains(state), "`{state}` not in full: {header}");
    }
    let second = row(terminal.backend().buffer(), 1);
    for state in ["✓ battery 87%", "✓ LKneePitch 48°C", "6.42 m · 0.08 m/s"] {
        assert!(second.contains(state), "`{state}` not in full: {second}");
    }
    let mut holding = walking_snapshot();
    holding.agent.watchdog = protocol::WatchdogState::SittingDown;
    holding.recording.dropped_messages = 3232;
    let terminal = draw(&observed(&holding), &holding, 80, 24);
    let header = row(terminal.backend().buffer(), 0);
    for state in ["✖ watchdog SITTING DOWN", "▲ ● REC 12.3 MB 3232 dropped"] {
        assert!(header.contains(state), "`{state}` not in full: {header}");
    }
}

#[test]
fn a_dead_recorder_is_an_alarm_not_a_red_rec() {
    let mut snapshot = walking_snapshot();
    snapshot.recording.alert = Some(
        "RECORDING STOPPED: flush failed: No space left on device (os error 28) (/tmp/a.mcap); 3232 messages kept, control goes on".into(),
    );
    let terminal = draw(&observed(&snapshot), &snapshot, 80, 24);
    let buffer = terminal.backend().buffer();
    let header = row(buffer, 0);
    assert!(header.contains("✖ REC STOPPED"), "{header}");
    assert!(
        !header.contains("● REC"),
        "a dead recorder must not look alive: {header}"
    );
    let banner = row(buffer, 2);
    assert!(
        banner.starts_with(" ✖ RECORDER: RECORDING STOPPED: flush failed"),
        "{banner}"
    );
    assert!(
        banner.trim_end().ends_with('…'),
        "a cut banner is marked: {banner}"
    );
    assert_eq!(buffer[(1, 2)].bg, Color::Red);
    insta::assert_snapshot!(terminal.backend());
}

#[test]
fn a_fallen_robot_is_told_to_stand_up_and_the_banner_follows_it() {
    let mut snapshot = walking_snapshot();
    snapshot.agent.fall_detected = true;
    snapshot.agent.arm = ArmState::Disarmed;
    snapshot.pose.torso.pitch = 1.4;
    let mut state = observed(&snapshot);
    // Lying and disarmed: u and w do nothing but say why (a arms it, relaxed, for getting up only).
    assert!(update(&mut state, UiInput::Key(KeyPress::char('u'))).is_empty());
    assert!(state.notice().is_some_and(|notice| notice.contains("Arm first")));
    assert!(update(&mut state, UiInput::Key(KeyPress::char('w'))).is_empty());
    assert!(
        state
            .notice()
            .is_some_and(|notice| notice.contains("get it up first"))
    );
    let terminal = draw(&state, &snapshot, 80, 24);
    let buffer = terminal.backend().buffer();
    let banner = row(buffer, 2);
    assert!(
        banner.contains("FELL: press a to arm, then u to get up (R stands the simulated one)"),
        "{banner}"
    );
    assert!(find(buffer, "arm to get up").is_some(), "the hint bar offers a");
    insta::assert_snapshot!(terminal.backend());
    // R resets the simulated robot.
    assert_eq!(
        update(&mut state, UiInput::Key(KeyPress::char('R'))),
        vec![station::ui::OperatorAction::ResetRobot]
    );
    // Upright again: arming is allowed and the banner says so.
    snapshot.pose.torso.pitch = 0.02;
    let mut state = observed(&snapshot);
    let terminal = draw(&state, &snapshot, 80, 24);
    assert!(row(terminal.backend().buffer(), 2).contains("upright again: press a to arm"));
    // The fixture's pad is off centre, so arming asks first: no longer refused for the fall.
    assert!(update(&mut state, UiInput::Key(KeyPress::char('a'))).is_empty());
    assert_eq!(state.overlay(), &station::ui::state::Overlay::ConfirmArm);
    // Cleared by the agent: the banner is gone.
    snapshot.agent.fall_detected = false;
    snapshot.agent.arm = ArmState::Armed;
    let terminal = draw(&observed(&snapshot), &snapshot, 80, 24);
    assert_eq!(row(terminal.backend().buffer(), 2).trim(), "");
}

#[test]
fn the_events_panel_wraps_and_scrolls_back_with_a_marker() {
    let mut snapshot = walking_snapshot();
    for index in 0..20 {
        snapshot.events.push(
            std::time::Duration::from_secs(90 + index),
            station::ui::events::Severity::Warning,
            format!("event {index}: a long sentence that has to wrap onto a second line at 80 columns"),
        );
    }
    let mut state = observed(&snapshot);
    let terminal = draw(&state, &snapshot, 80, 24);
    let screen = screen_text(terminal.backend().buffer());
    assert!(screen.contains("event 19: a long"), "{screen}");
    assert!(screen.contains("columns"), "the wrapped rest is shown: {screen}");
    assert!(screen.contains("Events ↑"), "older events are marked: {screen}");
    for _ in 0..2 {
        update(&mut state, UiInput::Key(KeyPress::plain(Key::PageUp)));
    }
    let terminal = draw(&state, &snapshot, 80, 24);
    let screen = screen_text(terminal.backend().buffer());
    assert!(screen.contains("↓10 newer"), "{screen}");
    assert!(screen.contains("event 9: a long"), "{screen}");
    assert!(!screen.contains("event 19:"), "{screen}");
    for _ in 0..2 {
        update(&mut state, UiInput::Key(KeyPress::plain(Key::PageDown)));
    }
    let terminal = draw(&state, &snapshot, 80, 24);
    assert!(screen_text(terminal.backend().buffer()).contains("event 19:"));
}

#[test]
fn the_joint_table_shows_every_reading_hottest_first_with_its_level() {
    let mut snapshot = walking_snapshot();
    let mut frame = protocol::SensorFrame::default();
    frame.temperature.legs.left.ankle_pitch = 106.0;
    frame.status.legs.left.ankle_pitch = 2;
    frame.stiffness.legs.left.ankle_pitch = 0.6;
    frame.current.legs.left.ankle_pitch = 1.25;
    // Single support on the left foot, weight on its heel; the right foot barely touches.
    frame.fsr.left = protocol::FootPressure {
        front_left: 0.4,
        front_right: 0.4,
        rear_left: 1.6,
        rear_right: 1.6,
    };
    frame.fsr.right.rear_left = 0.1;
    assert!(snapshot.apply_frame(&frame).is_ok());
    let mut state = observed(&snapshot);
    update(&mut state, UiInput::Key(KeyPress::char('j')));
    let terminal = draw(&state, &snapshot, 120, 40);
    let buffer = terminal.backend().buffer();
    let screen = screen_text(buffer);
    // A frame without targets (as in a log from before protocol 6) says so instead of showing zeros.
    assert!(
        screen.contains("Joints, worst first · target unknown"),
        "{screen}"
    );
    // The table's row (the header names the joint too, without the padding).
    let found = find(buffer, "✖ LAnklePitch   ").unwrap_or_default();
    assert!(
        row(buffer, found.1).contains("0.60  1.25 106.0"),
        "{}",
        row(buffer, found.1)
    );
    assert_eq!(buffer[found].fg, Color::Red, "a very hot joint is red");
    assert!(screen.contains("JOINT VERY HOT (LAnklePitch"), "{screen}");
    assert!(
        screen.contains("L 4.00 kg front 20 %  ·  R 0.10 kg in the air"),
        "{screen}"
    );
    insta::assert_snapshot!(terminal.backend());
}

#[test]
fn the_joint_table_shows_the_target_and_colours_the_error_by_its_level() {
    let mut snapshot = walking_snapshot();
    let mut frame = protocol::SensorFrame {
        stiffness: protocol::Joints::splat(1.0),
        ..protocol::SensorFrame::default()
    };
    let mut target = protocol::JointTargets::default();
    // The right knee is 20° short of its target (alarm), the left hip pitch 8° (warn), the rest on it.
    frame.position.legs.right.knee_pitch = 30_f32.to_radians();
    target.position.legs.right.knee_pitch = 50_f32.to_radians();
    frame.position.legs.left.hip_pitch = -20_f32.to_radians();
    target.position.legs.left.hip_pitch = -28_f32.to_radians();
    frame.target = Some(target);
    assert!(snapshot.apply_frame(&frame).is_ok());
    let mut state = observed(&snapshot);
    update(&mut state, UiInput::Key(KeyPress::char('j')));
    let terminal = draw(&state, &snapshot, 120, 40);
    let buffer = terminal.backend().buffer();
    let screen = screen_text(buffer);
    assert!(!screen.contains("target unknown"), "{screen}");
    assert!(screen.contains("pos°   tgt°  err°"), "{screen}");
    // Worst first: the alarm row, then the warning.
    let knee = find(buffer, "✖ RKneePitch").unwrap_or_default();
    let hip = find(buffer, "▲ LHipPitch").unwrap_or_default();
    assert!(knee.1 > 0 && hip.1 == knee.1 + 1, "{screen}");
    let knee_row = row(buffer, knee.1);
    assert!(knee_row.contains("+30.0  +50.0 -20.0"), "{knee_row}");
    assert!(
        row(buffer, hip.1).contains("-20.0  -28.0  +8.0"),
        "{}",
        row(buffer, hip.1)
    );
    let column = |line: &str, text: &str| {
        line.find(text)
            .map_or(0, |byte| line[..byte].chars().count() as u16)
    };
    let knee_error = column(&knee_row, "-20.0");
    assert_eq!(
        buffer[(knee_error, knee.1)].fg,
        Color::Red,
        "a 20° error is an alarm"
    );
    let hip_error = column(&row(buffer, hip.1), "+8.0");
    assert_eq!(buffer[(hip_error, hip.1)].fg, Color::Yellow, "an 8° error warns");
    // At 80×24 the table keeps the error and drops the target.
    let narrow = draw(&state, &snapshot, 80, 24);
    let narrow_screen = screen_text(narrow.backend().buffer());
    assert!(narrow_screen.contains("pos°  err° temp°"), "{narrow_screen}");
}

#[test]
fn no_color_keeps_every_state_readable_without_colour() {
    let mut snapshot = walking_snapshot();
    snapshot.agent.battery = protocol::BatteryLevel::Low;
    let mut state = observed(&snapshot);
    state.set_monochrome(true);
    let terminal = draw(&state, &snapshot, 80, 24);
    let buffer = terminal.backend().buffer();
    assert!(
        buffer
            .content
            .iter()
            .all(|cell| cell.fg == Color::Reset && cell.bg == Color::Reset),
        "a colour is left"
    );
    let (x, y) = find(buffer, "ARMED").unwrap_or_default();
    assert!(
        buffer[(x, y)]
            .modifier
            .contains(ratatui::style::Modifier::REVERSED),
        "badges stand out"
    );
    assert!(row(buffer, 1).contains("▲ battery 87%"), "{}", row(buffer, 1));
    assert!(row(buffer, 2).contains("▲ BATTERY LOW"), "{}", row(buffer, 2));
}

#[test]
fn no_pose_is_drawn_from_no_data() {
    let snapshot = UiSnapshot::default();
    let terminal = draw(&observed(&snapshot), &snapshot, 80, 24);
    assert!(find(terminal.backend().buffer(), "no pose from the").is_some());
}

/// A robot without an IMU calibration is named in the Terrain panel at 80×24, with the command that makes
/// one; a calibrated one says so quietly.
#[test]
fn the_terrain_panel_says_whether_the_imu_is_calibrated_at_80x24() {
    let mut snapshot = walking_snapshot();
    snapshot.terrain.imu_calibrated = Some(false);
    let terminal = draw(&observed(&snapshot), &snapshot, 80, 24);
    let screen = screen_text(terminal.backend().buffer());
    assert!(screen.contains("imu  RAW: calibrate-imu "), "{screen}");
    snapshot.terrain.imu_calibrated = Some(true);
    let terminal = draw(&observed(&snapshot), &snapshot, 80, 24);
    let screen = screen_text(terminal.backend().buffer());
    assert!(
        screen.contains("imu  calibrated") && !screen.contains("RAW"),
        "{screen}"
    );
}
