//! The operator drives the simulated robot with the keyboard, in lockstep: the drive key goes through the
//! UI's pure `update` (as the terminal delivers it: a press, the auto-repeat delay, then repeats), the
//! runtime's `Driver` turns it into `OperatorEvent::Steer`, and the station, the robot core and the
//! simulator (heading assist off, no pushes) run as in a live session. Holding ← turns the robot left by
//! about the commanded rate; letting go stops the turn.

use control::station::{OperatorEvent, StationConfig};
use session::lockstep::{Lockstep, LockstepConfig};
use sim::{Course, DisturbanceConfig, HeadingAssist};
use station::runtime::drive::Driver;
use station::runtime::live::operator_event;
use station::ui::{Key, KeyBindings, KeyPress, Observation, OperatorAction, UiInput, UiState, update};

/// When the operator arms, asks to walk, starts and stops holding ←, and when the run ends (s).
const WALK_AT: f64 = 3.0;
const HOLD_FROM: f64 = 4.0;
const HOLD_UNTIL: f64 = 10.0;
const END: f64 = 13.0;

/// The terminal's auto-repeat: the delay before the first repeat, then the interval.
const REPEAT_DELAY: f64 = 0.5;
const REPEAT_INTERVAL: f64 = 0.033;

struct Run {
    /// The torso's true yaw (rad) and time (s), every cycle.
    yaw: Vec<(f64, f64)>,
    fell: bool,
    /// The largest turn rate the station sent, rad/s.
    turn_sent: f32,
    /// Actions the operator's keys produced that the core does not take.
    unexpected: Vec<String>,
}

fn drive(seed: u64) -> Run {
    let gaits = session::setup::gait_choices().expect("shipped gait database");
    let mut config = LockstepConfig::with_simulator(Course::flat(), seed, StationConfig::new(gaits))
        .with_disturbances(DisturbanceConfig {
            push_rate: 0.0,
            ..DisturbanceConfig::default()
        });
    config.sim.heading_assist = HeadingAssist::none();
    let mut lockstep = Lockstep::new(config).expect("lockstep");
    let mut ui = UiState::new(KeyBindings::default());
    let mut driver = Driver::default();
    let mut next_press = HOLD_FROM;
    let mut walked = false;
    // What the UI would observe from the snapshots: the arm state, a centred pad, an upright robot.
    let mut observation = Observation {
        pad_centred: true,
        upright: true,
        ..Observation::default()
    };
    let mut run = Run {
        yaw: Vec::new(),
        fell: false,
        turn_sent: 0.0,
        unexpected: Vec::new(),
    };
    while lockstep.now().as_secs_f64() < END {
        let now = lockstep.now();
        let seconds = now.as_secs_f64();
        let mut keys = Vec::new();
        if now.is_zero() {
            keys.push(KeyPress::char('a'));
        }
        if seconds >= WALK_AT && !walked {
            walked = true;
            keys.push(KeyPress::char('w'));
        }
        if seconds >= next_press && seconds < HOLD_UNTIL {
            keys.push(KeyPress::plain(Key::Left));
            next_press += if next_press == HOLD_FROM {
                REPEAT_DELAY
            } else {
                REPEAT_INTERVAL
            };
        }
        let mut events = Vec::new();
        update(&mut ui, UiInput::Observe(observation));
        for key in keys {
            for action in update(&mut ui, UiInput::Key(key)) {
                match (action, operator_event(&action)) {
                    (OperatorAction::Drive(direction), _) => driver.press(direction, now),
                    (_, Some(event)) => {
                        if event == OperatorEvent::Walk {
                            driver.walk_started();
                        }
                        events.push(event);
                    }
                    (other, None) => run.unexpected.push(other.to_string()),
                }
            }
        }
        if let Some(request) = driver.step(now, &Default::default()) {
            run.turn_sent = run.turn_sent.max(request.turn);
            events.push(OperatorEvent::Steer(request));
        }
        let report = lockstep.cycle(&events, None);
        run.fell |= report.frame.agent.fall_detected;
        observation.arm = report.frame.agent.arm;
        run.yaw.push((seconds, report.truth.torso.yaw));
    }
    run
}

/// The yaw at the first cycle at or after `time`, rad.
fn yaw_at(run: &Run, time: f64) -> f64 {
    run.yaw
        .iter()
        .find(|(at, _)| *at >= time)
        .map(|(_, yaw)| *yaw)
        .expect("a cycle at that time")
}

#[test]
fn holding_the_turn_key_turns_the_robot_left_and_letting_go_stops_it() {
    let run = drive(1);
    assert!(!run.fell, "the robot fell");
    assert!(run.unexpected.is_empty(), "{:?}", run.unexpected);
    // Half the agent's 0.5 rad/s turn limit (the default 50 % speed limit), held for 6 s: 1.5 rad asked,
    // less the acceleration limits' ramp.
    assert!(
        (run.turn_sent - 0.25).abs() < 1e-6,
        "sent {} rad/s",
        run.turn_sent
    );
    let turned = yaw_at(&run, HOLD_UNTIL + 0.5) - yaw_at(&run, HOLD_FROM);
    assert!(
        (1.3..=1.8).contains(&turned),
        "turned {:.0}° while ← was held (asked about 86°)",
        turned.to_degrees()
    );
    println!(
        "turned {:.1}° while ← was held for 6 s; sent {} rad/s",
        turned.to_degrees(),
        run.turn_sent
    );
    // Released: the request is zero within 150 ms and the robot steps in place.
    let after = yaw_at(&run, END - 0.05) - yaw_at(&run, HOLD_UNTIL + 1.0);
    assert!(
        after.abs() < 8f64.to_radians(),
        "turned {:.1}° in the 2 s after the key was let go",
        after.to_degrees()
    );
    println!("turned {:.1}° in the 2 s after the release", after.to_degrees());
}
