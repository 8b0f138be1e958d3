//! The terminal loop's decisions without a terminal: redraws are capped at 30 per second after a key and 10
//! per second for new data, happen only when something changed, and the loop always sleeps between looks (no busy waiting).

use std::time::{Duration, Instant};

use ratatui::Terminal;
use ratatui::backend::TestBackend;
use station::ui::driver::{DATA_INTERVAL, FRAME_INTERVAL, SharedSnapshot, UiDriver};
use station::ui::fixtures::walking_snapshot;
use station::ui::{KeyBindings, KeyPress, OperatorAction};

#[test]
fn redraws_only_on_change_and_at_most_every_frame_interval() {
    let source = SharedSnapshot::new(walking_snapshot());
    let mut terminal = Terminal::new(TestBackend::new(120, 40)).unwrap();
    let mut driver = UiDriver::new(KeyBindings::default());
    let start = Instant::now();

    assert!(driver.refresh(&source).is_empty());
    assert!(driver.draw_if_due(&mut terminal, start).unwrap(), "first frame");
    assert!(
        !driver
            .draw_if_due(&mut terminal, start + FRAME_INTERVAL * 2)
            .unwrap(),
        "nothing changed"
    );

    let later = start + FRAME_INTERVAL * 2;
    driver.key(KeyPress::char('i'));
    assert!(driver.draw_if_due(&mut terminal, later).unwrap());
    driver.key(KeyPress::char('i'));
    let soon = later + Duration::from_millis(5);
    assert!(
        !driver.draw_if_due(&mut terminal, soon).unwrap(),
        "capped at 30 fps"
    );
    let wait = driver.wait_time(soon);
    assert!(wait > Duration::ZERO && wait <= FRAME_INTERVAL, "{wait:?}");
    assert!(driver.draw_if_due(&mut terminal, later + FRAME_INTERVAL).unwrap());

    assert!(driver.refresh(&source).is_empty());
    let idle = later + FRAME_INTERVAL * 3;
    assert!(
        !driver.draw_if_due(&mut terminal, idle).unwrap(),
        "same generation: no redraw"
    );
    assert_eq!(
        driver.wait_time(idle),
        FRAME_INTERVAL,
        "idle: sleep a whole frame"
    );

    // New data alone redraws at 10 Hz: not before DATA_INTERVAL after the last frame.
    source.update(|snapshot| snapshot.session_time += Duration::from_secs(1));
    driver.refresh(&source);
    let last_frame = later + FRAME_INTERVAL;
    assert!(
        !driver
            .draw_if_due(&mut terminal, last_frame + FRAME_INTERVAL * 2)
            .unwrap(),
        "new data within 100 ms of the last frame: wait"
    );
    let wait = driver.wait_time(last_frame + FRAME_INTERVAL * 2);
    assert_eq!(wait, DATA_INTERVAL - FRAME_INTERVAL * 2);
    assert!(
        driver
            .draw_if_due(&mut terminal, last_frame + DATA_INTERVAL)
            .unwrap(),
        "new snapshot: redraw at 10 Hz"
    );
}

#[test]
fn keys_produce_actions_immediately_regardless_of_the_frame_cap() {
    let source = SharedSnapshot::new(walking_snapshot());
    let mut terminal = Terminal::new(TestBackend::new(80, 24)).unwrap();
    let mut driver = UiDriver::new(KeyBindings::default());
    driver.refresh(&source);
    driver.draw_if_due(&mut terminal, Instant::now()).unwrap();
    assert_eq!(
        driver.key(KeyPress::char(' ')),
        vec![OperatorAction::EmergencyStop]
    );
    assert!(driver.state().emergency_latched());
}
