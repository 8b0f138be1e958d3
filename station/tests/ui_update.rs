//! Behaviour of the pure `update` function: the emergency stop comes first, confirmations guard arming
//! with the pad off centre and quitting when not disarmed, simulator-only keys, review transport, and the
//! calibration wizard driven through observations.

use std::time::Duration;

use protocol::{ArmState, GaitTag};
use station::ui::keys::{Key, KeyBindings, KeyPress};
use station::ui::pad_status::PadAxes;
use station::ui::snapshot::RobotKind;
use station::ui::state::Overlay;
use station::ui::telemetry::TerrainClass;
use station::ui::{Observation, OperatorAction, Seek, UiInput, UiState, update};

fn live(arm: ArmState) -> Observation {
    Observation {
        arm,
        robot: RobotKind::Simulator,
        pad_centred: true,
        ground_truth: Some(TerrainClass::Flat),
        ..Observation::default()
    }
}

fn state_with(observation: Observation) -> UiState {
    let mut state = UiState::new(KeyBindings::default());
    assert!(update(&mut state, UiInput::Observe(observation)).is_empty());
    state
}

fn press(state: &mut UiState, character: char) -> Vec<OperatorAction> {
    update(state, UiInput::Key(KeyPress::char(character)))
}

fn press_key(state: &mut UiState, key: Key) -> Vec<OperatorAction> {
    update(state, UiInput::Key(KeyPress::plain(key)))
}

#[test]
fn emergency_stop_comes_before_an_open_confirmation() {
    let mut state = state_with(Observation {
        pad_centred: false,
        ..live(ArmState::Disarmed)
    });
    assert!(press(&mut state, 'a').is_empty());
    assert_eq!(state.overlay(), &Overlay::ConfirmArm);
    assert_eq!(press(&mut state, ' '), vec![OperatorAction::EmergencyStop]);
    assert_eq!(
        state.overlay(),
        &Overlay::None,
        "a pending arm must not survive an emergency stop"
    );
    assert!(state.emergency_latched());
    // Confirming now must not arm: the dialog is gone.
    assert!(press(&mut state, 'y').is_empty());
}

#[test]
fn emergency_stop_works_inside_help_and_the_wizard() {
    let mut state = state_with(live(ArmState::Armed));
    press(&mut state, '?');
    assert_eq!(press(&mut state, ' '), vec![OperatorAction::EmergencyStop]);
    press(&mut state, '?');
    assert_eq!(press(&mut state, 'c'), vec![OperatorAction::CalibrationStarted]);
    assert!(matches!(state.overlay(), Overlay::Wizard(_)));
    assert_eq!(press(&mut state, ' '), vec![OperatorAction::EmergencyStop]);
    assert!(matches!(state.overlay(), Overlay::Wizard(_)));
}

#[test]
fn arming_asks_only_when_the_pad_is_off_centre() {
    let mut state = state_with(live(ArmState::Disarmed));
    assert_eq!(press(&mut state, 'a'), vec![OperatorAction::Arm]);

    let mut state = state_with(Observation {
        pad_centred: false,
        ..live(ArmState::Disarmed)
    });
    assert!(press(&mut state, 'a').is_empty());
    assert!(
        press(&mut state, 'w').is_empty(),
        "other keys do nothing while asking"
    );
    assert!(press(&mut state, 'n').is_empty());
    assert_eq!(state.overlay(), &Overlay::None);
    press(&mut state, 'a');
    assert_eq!(press(&mut state, 'y'), vec![OperatorAction::Arm]);
}

#[test]
fn a_latched_stop_must_be_disarmed_before_arming_or_walking() {
    let mut state = state_with(live(ArmState::Armed));
    press(&mut state, ' ');
    assert!(press(&mut state, 'a').is_empty());
    assert!(press(&mut state, 'w').is_empty());
    assert!(
        state.notice().is_some_and(|notice| notice.contains("press d")),
        "{:?}",
        state.notice()
    );
    assert_eq!(press(&mut state, 's'), vec![OperatorAction::Stand]);
    assert_eq!(press(&mut state, 'd'), vec![OperatorAction::Disarm]);
    assert!(!state.emergency_latched());
    update(&mut state, UiInput::Observe(live(ArmState::Disarmed)));
    assert_eq!(press(&mut state, 'a'), vec![OperatorAction::Arm]);

    // A stop reported by the agent (not pressed here) blocks arming too.
    let mut state = state_with(live(ArmState::EmergencyStopped));
    assert!(press(&mut state, 'a').is_empty());
}

#[test]
fn quitting_asks_unless_disarmed_and_ctrl_c_is_the_same() {
    let mut state = state_with(live(ArmState::Disarmed));
    assert_eq!(press(&mut state, 'q'), vec![OperatorAction::Quit]);
    assert!(state.should_quit());

    for arm in [ArmState::Armed, ArmState::EmergencyStopped] {
        let mut state = state_with(live(arm));
        assert!(update(&mut state, UiInput::Key(KeyPress::CONTROL_C)).is_empty());
        assert_eq!(state.overlay(), &Overlay::ConfirmQuit);
        assert!(press_key(&mut state, Key::Escape).is_empty());
        assert!(!state.should_quit());
        press(&mut state, 'q');
        assert_eq!(press(&mut state, 'y'), vec![OperatorAction::Quit]);
        assert!(state.should_quit());
    }
}

#[test]
fn gait_keys_cycle_and_return_to_automatic() {
    let mut state = state_with(live(ArmState::Armed));
    let forced: Vec<_> = (0..4).flat_map(|_| press(&mut state, 'g')).collect();
    assert_eq!(
        forced,
        vec![
            OperatorAction::ForceGait(GaitTag::Flat),
            OperatorAction::ForceGait(GaitTag::Uphill),
            OperatorAction::ForceGait(GaitTag::Downhill),
            OperatorAction::ForceGait(GaitTag::Flat),
        ]
    );
    assert_eq!(press(&mut state, 'G'), vec![OperatorAction::AutomaticGait]);
    assert_eq!(state.forced_gait(), None);
    assert_eq!(
        press(&mut state, 'g'),
        vec![OperatorAction::ForceGait(GaitTag::Flat)]
    );
    assert_eq!(press(&mut state, 'r'), vec![OperatorAction::ToggleRecording]);
    assert_eq!(press(&mut state, 'w'), vec![OperatorAction::Walk]);
}

#[test]
fn terrain_and_push_only_in_the_simulator() {
    let mut state = state_with(Observation {
        ground_truth: Some(TerrainClass::Uphill),
        ..live(ArmState::Armed)
    });
    assert_eq!(
        press(&mut state, 't'),
        vec![OperatorAction::ChangeTerrain(TerrainClass::Downhill)]
    );
    assert_eq!(press(&mut state, 'p'), vec![OperatorAction::Push]);

    let mut state = state_with(Observation {
        robot: RobotKind::Real,
        ..live(ArmState::Armed)
    });
    assert!(press(&mut state, 't').is_empty());
    assert!(press(&mut state, 'p').is_empty());
    assert!(
        state
            .notice()
            .is_some_and(|notice| notice.contains("only in the simulator"))
    );
}

#[test]
fn review_keys_drive_the_transport_and_space_does_not_stop() {
    let mut state = state_with(Observation {
        review: true,
        ..live(ArmState::Disarmed)
    });
    assert_eq!(press(&mut state, ' '), vec![OperatorAction::PlayPause]);
    assert_eq!(
        press_key(&mut state, Key::Left),
        vec![OperatorAction::Seek(Seek::Backward(Duration::from_secs(5)))]
    );
    assert_eq!(
        press_key(&mut state, Key::Right),
        vec![OperatorAction::Seek(Seek::Forward(Duration::from_secs(5)))]
    );
    assert_eq!(
        press(&mut state, '.'),
        vec![OperatorAction::Seek(Seek::NextEvent)]
    );
    assert_eq!(
        press(&mut state, ','),
        vec![OperatorAction::Seek(Seek::PreviousEvent)]
    );
    assert_eq!(press(&mut state, ']'), vec![OperatorAction::Speed(2.0)]);
    for _ in 0..10 {
        press(&mut state, ']');
    }
    assert_eq!(press(&mut state, ']'), vec![OperatorAction::Speed(16.0)]);
    for _ in 0..10 {
        press(&mut state, '[');
    }
    assert_eq!(state.review_speed(), 0.25);
    assert!(press(&mut state, 'a').is_empty());
    assert!(
        state
            .notice()
            .is_some_and(|notice| notice.contains("recorded log"))
    );
    assert_eq!(press(&mut state, 'q'), vec![OperatorAction::Quit]);
}

#[test]
fn wizard_measures_from_observations_and_can_be_cancelled() {
    let mut state = state_with(live(ArmState::Disarmed));
    assert_eq!(press(&mut state, 'c'), vec![OperatorAction::CalibrationStarted]);
    let raw = |value: f32| {
        UiInput::Observe(Observation {
            pad_raw: PadAxes {
                left_x: value,
                left_y: value,
                right_x: value,
                right_y: value,
            },
            ..live(ArmState::Disarmed)
        })
    };
    let mut outcome = Vec::new();
    for _axis in 0..4 {
        update(&mut state, raw(0.01));
        press_key(&mut state, Key::Enter);
        update(&mut state, raw(-0.97));
        update(&mut state, raw(0.99));
        for _step in 0..4 {
            outcome = press_key(&mut state, Key::Enter);
        }
    }
    let [OperatorAction::CalibrationFinished(calibration)] = outcome.as_slice() else {
        panic!("expected a finished calibration, got {outcome:?}");
    };
    assert_eq!(calibration.axes.left_y.minimum, -0.97);
    assert_eq!(calibration.axes.right_y.maximum, 0.99);
    assert_eq!(state.overlay(), &Overlay::None);

    press(&mut state, 'c');
    assert_eq!(
        press_key(&mut state, Key::Escape),
        vec![OperatorAction::CalibrationCancelled]
    );
}

#[test]
fn rebound_keys_replace_the_defaults() {
    let bindings = KeyBindings {
        emergency_stop: KeyPress::char('x'),
        ..KeyBindings::default()
    };
    assert_eq!(bindings.validate(), Ok(()));
    let mut state = UiState::new(bindings);
    update(&mut state, UiInput::Observe(live(ArmState::Armed)));
    assert!(press(&mut state, ' ').is_empty());
    assert_eq!(press(&mut state, 'x'), vec![OperatorAction::EmergencyStop]);
}

#[test]
fn next_signal_key_cycles_the_chart() {
    let mut state = state_with(live(ArmState::Disarmed));
    let first = state.signal();
    press(&mut state, 'i');
    assert_ne!(state.signal(), first);
    for _ in 0..6 {
        press(&mut state, 'i');
    }
    assert_eq!(state.signal(), first);
}

#[test]
fn the_label_key_steps_through_the_terrains_and_back_to_none_on_a_real_robot_too() {
    let mut state = state_with(Observation {
        robot: RobotKind::Real,
        ground_truth: None,
        ..live(ArmState::Armed)
    });
    let expected = [
        Some(TerrainClass::Flat),
        Some(TerrainClass::Uphill),
        Some(TerrainClass::Downhill),
        None,
    ];
    for label in expected {
        assert_eq!(press(&mut state, 'l'), vec![OperatorAction::LabelTerrain(label)]);
    }
}

#[test]
fn relax_is_direct_for_a_seated_robot_and_asks_first_for_a_standing_one() {
    use station::ui::{KeyBindings, KeyPress, Observation, OperatorAction, UiInput, UiState, update};
    let mut state = UiState::new(KeyBindings::default());
    let standing = Observation {
        safe_to_relax: false,
        ..Observation::default()
    };
    update(&mut state, UiInput::Observe(standing));
    assert!(update(&mut state, UiInput::Key(KeyPress::char('X'))).is_empty());
    assert_eq!(
        update(&mut state, UiInput::Key(KeyPress::char('y'))),
        vec![OperatorAction::ForceRelax]
    );
    let seated = Observation {
        safe_to_relax: true,
        ..Observation::default()
    };
    update(&mut state, UiInput::Observe(seated));
    assert_eq!(
        update(&mut state, UiInput::Key(KeyPress::char('X'))),
        vec![OperatorAction::Relax]
    );
}

#[test]
fn drive_keys_drive_live_and_seek_in_review() {
    use station::ui::drive::{DriveKey, SpeedLimitStep};
    let mut state = state_with(live(ArmState::Armed));
    for (key, direction) in [
        (Key::Up, DriveKey::Forward),
        (Key::Down, DriveKey::Backward),
        (Key::Left, DriveKey::TurnLeft),
        (Key::Right, DriveKey::TurnRight),
    ] {
        assert_eq!(press_key(&mut state, key), vec![OperatorAction::Drive(direction)]);
    }
    assert_eq!(
        press(&mut state, ','),
        vec![OperatorAction::Drive(DriveKey::SidestepLeft)]
    );
    assert_eq!(
        press(&mut state, '.'),
        vec![OperatorAction::Drive(DriveKey::SidestepRight)]
    );
    assert_eq!(
        press(&mut state, '+'),
        vec![OperatorAction::SpeedLimit(SpeedLimitStep::Up)]
    );
    assert_eq!(
        press(&mut state, '-'),
        vec![OperatorAction::SpeedLimit(SpeedLimitStep::Down)]
    );
    // The same arrows seek in review; nothing drives there.
    let mut review = state_with(Observation {
        review: true,
        ..live(ArmState::Disarmed)
    });
    assert_eq!(
        press_key(&mut review, Key::Left),
        vec![OperatorAction::Seek(Seek::Backward(Duration::from_secs(5)))]
    );
}

#[test]
fn drive_keys_are_refused_under_a_latched_stop_read_only_and_in_dialogs() {
    let mut state = state_with(live(ArmState::Armed));
    assert_eq!(press(&mut state, ' '), vec![OperatorAction::EmergencyStop]);
    assert!(press_key(&mut state, Key::Up).is_empty());
    assert!(
        state
            .notice()
            .is_some_and(|notice| notice.contains("nothing drives until you press d")),
        "{:?}",
        state.notice()
    );
    let mut read_only = state_with(Observation {
        read_only: true,
        remote: true,
        ..live(ArmState::Disarmed)
    });
    assert!(press_key(&mut read_only, Key::Left).is_empty());
    assert!(
        read_only
            .notice()
            .is_some_and(|notice| notice.contains("Read-only"))
    );
    // With the help open the arrows do nothing; in the wizard they adjust, they do not drive.
    let mut help = state_with(live(ArmState::Armed));
    press(&mut help, '?');
    assert!(press_key(&mut help, Key::Up).is_empty());
    let mut wizard = state_with(live(ArmState::Armed));
    assert_eq!(press(&mut wizard, 'c'), vec![OperatorAction::CalibrationStarted]);
    assert!(
        !press_key(&mut wizard, Key::Right)
            .iter()
            .any(|action| matches!(action, OperatorAction::Drive(_)))
    );
}
