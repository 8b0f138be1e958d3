//! The watchdog on a virtual clock, one body cycle at a time.

use super::*;

const CYCLE: Duration = Duration::from_millis(12);
const WALKING: Activity = Activity {
    walking: true,
    stiff: true,
};

fn run_until(
    watchdog: &mut Watchdog,
    from: Duration,
    to: Duration,
    activity: Activity,
) -> Vec<(Duration, WatchdogState)> {
    let mut changes = Vec::new();
    let mut now = from;
    while now <= to {
        if let Some(state) = watchdog.update(now, activity) {
            changes.push((now, state));
        }
        now += CYCLE;
    }
    changes
}

#[test]
fn silence_stops_walking_then_sits_within_three_seconds() {
    let config = WatchdogConfig::default();
    assert!(config.heartbeat_timeout + config.sit_duration <= Duration::from_secs(3));
    let mut watchdog = Watchdog::new(config, Duration::ZERO);
    let changes = run_until(&mut watchdog, Duration::ZERO, Duration::from_secs(5), WALKING);
    let states: Vec<_> = changes.iter().map(|(_, state)| *state).collect();
    assert_eq!(
        states,
        [
            WatchdogState::HoldingStand,
            WatchdogState::SittingDown,
            WatchdogState::Seated
        ]
    );
    assert!(changes[0].0 <= Duration::from_millis(500 + 12));
    assert!(changes[2].0 <= Duration::from_secs(3));
}

#[test]
fn fresh_setpoints_and_heartbeats_keep_it_nominal() {
    let mut watchdog = Watchdog::new(WatchdogConfig::default(), Duration::ZERO);
    let mut now = Duration::ZERO;
    while now < Duration::from_secs(10) {
        if now.as_millis().is_multiple_of(96) {
            watchdog.heartbeat(now);
            watchdog.setpoint(now);
        }
        assert_eq!(watchdog.update(now, WALKING), None);
        now += CYCLE;
    }
}

#[test]
fn heartbeats_without_setpoints_stop_walking_but_do_not_sit() {
    let mut watchdog = Watchdog::new(WatchdogConfig::default(), Duration::ZERO);
    let mut now = Duration::ZERO;
    while now < Duration::from_secs(6) {
        watchdog.heartbeat(now);
        watchdog.update(now, WALKING);
        now += CYCLE;
    }
    assert_eq!(watchdog.state(), WatchdogState::HoldingStand);
}

#[test]
fn it_never_resumes_without_arm() {
    let mut watchdog = Watchdog::new(WatchdogConfig::default(), Duration::ZERO);
    run_until(&mut watchdog, Duration::ZERO, Duration::from_secs(4), WALKING);
    assert_eq!(watchdog.state(), WatchdogState::Seated);
    // The station comes back: heartbeats and setpoints flow again, and nothing changes.
    let mut now = Duration::from_secs(4);
    while now < Duration::from_secs(8) {
        watchdog.heartbeat(now);
        watchdog.setpoint(now);
        assert_eq!(watchdog.update(now, WALKING), None);
        now += CYCLE;
    }
    watchdog.arm(now);
    assert_eq!(watchdog.state(), WatchdogState::Nominal);
    assert_eq!(watchdog.update(now + CYCLE, WALKING), None);
}

#[test]
fn a_relaxed_robot_is_left_alone() {
    let mut watchdog = Watchdog::new(WatchdogConfig::default(), Duration::ZERO);
    let relaxed = Activity {
        walking: false,
        stiff: false,
    };
    assert!(run_until(&mut watchdog, Duration::ZERO, Duration::from_secs(10), relaxed).is_empty());
}

#[test]
fn sit_progress_runs_from_zero_to_one() {
    let config = WatchdogConfig::default();
    let mut watchdog = Watchdog::new(config, Duration::ZERO);
    let standing = Activity {
        walking: false,
        stiff: true,
    };
    watchdog.update(config.heartbeat_timeout, standing);
    assert_eq!(watchdog.state(), WatchdogState::SittingDown);
    assert_eq!(watchdog.sit_progress(config.heartbeat_timeout), 0.0);
    let halfway = config.heartbeat_timeout + config.sit_duration / 2;
    assert!((watchdog.sit_progress(halfway) - 0.5).abs() < 1e-3);
    watchdog.update(config.heartbeat_timeout + config.sit_duration, standing);
    assert_eq!(watchdog.sit_progress(Duration::from_secs(100)), 1.0);
}
