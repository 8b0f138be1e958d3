//! The real operator UI in a real terminal: start the `station` binary in tmux at 120×40 against the
//! loopback simulator, wait for the link, press arm, walk, hold ← to turn (the header shows the command and
//! the gyroscope's turn), emergency stop, help and quit (with its confirmation), read the screen with `capture-pane` after each step, and check the exit status is 0.
//!
//! One tmux server on a private socket, one session, every wait bounded.

use std::path::PathBuf;
use std::time::Duration;

use tests::tmux::{Tmux, shell_quote, wait_for_file};

fn scratch_directory() -> PathBuf {
    let directory = std::env::temp_dir().join(format!("tui-tmux-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(directory.join("config")).expect("scratch config directory");
    std::fs::create_dir_all(directory.join("data")).expect("scratch data directory");
    directory
}

/// The turn rate the header's `gyro ⟲+12°/s` reads, degrees per second.
fn gyro_turn(screen: &str) -> Option<i32> {
    let after = screen.split("gyro ⟲").nth(1)?;
    let number: String = after
        .chars()
        .take_while(|c| *c == '+' || *c == '-' || c.is_ascii_digit())
        .collect();
    number.parse().ok()
}

#[test]
fn operator_arms_walks_stops_and_quits_in_a_real_terminal() {
    let station = tests::binary("station").unwrap();
    let scratch = scratch_directory();
    let status_file = scratch.join("exit-status");
    // A private HOME and XDG directories: default keys, and recordings that do not land in the user's home.
    let command = format!(
        "env HOME={home} XDG_CONFIG_HOME={config} XDG_DATA_HOME={data} {station} --terrain flat; \
         echo \"exit=$?\" > {status}",
        home = shell_quote(&scratch),
        config = shell_quote(&scratch.join("config")),
        data = shell_quote(&scratch.join("data")),
        station = shell_quote(&station),
        status = shell_quote(&status_file),
    );
    let tmux = Tmux::start("nao-tui-test", 120, 40, &command).expect("tmux session");

    // The loopback simulator runs in the station's own process: no link, and the header says so.
    let (linked, _, screen) = tmux.wait_for(Duration::from_secs(30), |screen| screen.contains("LOCAL SIM"));
    assert!(
        linked,
        "the loopback simulator did not start within 30 s:\n{screen}"
    );
    assert!(screen.contains("SIMULATOR"), "{screen}");
    assert!(screen.contains("DISARMED"), "{screen}");
    // The robot core says which robot it drives from the first frame.
    let (identified, _, screen) = tmux.wait_for(Duration::from_secs(5), |screen| {
        screen.contains("SIM") && !screen.contains("(no body ID)")
    });
    assert!(identified, "no body ID shown:\n{screen}");

    tmux.keys(&["a"]).expect("send keys");
    let (armed, _, screen) = tmux.wait_for(Duration::from_secs(5), |screen| {
        screen.contains(" ARMED ") && !screen.contains("DISARMED")
    });
    assert!(armed, "arming did not show:\n{screen}");

    tmux.keys(&["w"]).expect("send keys");
    // The phase gauge replaces "not walking" once the agent reports a walk phase.
    let (walking, _, screen) = tmux.wait_for(Duration::from_secs(10), |screen| {
        screen.contains("phase ") && screen.contains(" · period ") && !screen.contains("not walking")
    });
    assert!(walking, "walking did not show (phase gauge):\n{screen}");

    // Hold ← (one press per look at the screen, about every 60 ms, as a terminal's auto-repeat would):
    // the header shows the command, half the agent's 0.5 rad/s turn limit, and the robot's gyroscope
    // soon reads it turning left.
    let (turning, _, screen) = tmux.wait_for(Duration::from_secs(10), |screen| {
        let _ = tmux.keys(&["Left"]);
        screen.contains("⟲+14°/s") && gyro_turn(screen).is_some_and(|rate| rate >= 5)
    });
    assert!(
        turning,
        "holding ← did not show the command and turn the robot:\n{screen}"
    );

    tmux.keys(&["Space"]).expect("send keys");
    let (stopped, _, screen) = tmux.wait_for(Duration::from_secs(5), |screen| {
        screen.contains("EMERGENCY STOP latched on the robot")
    });
    assert!(
        stopped,
        "the emergency stop was not confirmed by the robot:\n{screen}"
    );
    assert!(screen.contains("disarm (clears stop)"), "{screen}");

    tmux.keys(&["?"]).expect("send keys");
    let (help, _, screen) = tmux.wait_for(Duration::from_secs(5), |screen| {
        screen.contains("EMERGENCY STOP: latches")
    });
    assert!(help, "help did not open:\n{screen}");
    tmux.keys(&["?"]).expect("send keys");
    let (closed, _, screen) = tmux.wait_for(Duration::from_secs(5), |screen| {
        !screen.contains("EMERGENCY STOP: latches")
    });
    assert!(closed, "help did not close:\n{screen}");

    // Emergency-stopped is not disarmed, so quitting must ask first; "n" keeps the station running.
    tmux.keys(&["q"]).expect("send keys");
    let (asked, _, screen) = tmux.wait_for(Duration::from_secs(5), |screen| screen.contains("Quit anyway?"));
    assert!(asked, "quit did not ask for confirmation:\n{screen}");
    tmux.keys(&["n"]).expect("send keys");
    let (kept, _, screen) = tmux.wait_for(Duration::from_secs(5), |screen| !screen.contains("Quit anyway?"));
    assert!(
        kept && !status_file.exists(),
        "the station quit without confirmation:\n{screen}"
    );

    tmux.keys(&["q"]).expect("send keys");
    let (asked, _, screen) = tmux.wait_for(Duration::from_secs(5), |screen| screen.contains("Quit anyway?"));
    assert!(asked, "quit did not ask the second time:\n{screen}");
    tmux.keys(&["y"]).expect("send keys");

    let status = wait_for_file(&status_file, Duration::from_secs(15));
    assert_eq!(
        status.trim(),
        "exit=0",
        "station did not exit cleanly; screen:\n{}",
        tmux.screen()
    );
    let _ = std::fs::remove_dir_all(&scratch);
}
