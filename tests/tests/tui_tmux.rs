//! The real operator UI in a real terminal: start the `station` binary in tmux at 120×40 against the
//! loopback simulator, wait for the link, press arm, walk, emergency stop, help and quit (with its
//! confirmation), read the screen with `capture-pane` after each step, and check the exit status is 0.
//!
//! One tmux server on a private socket, one session, every wait bounded.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// A tmux server of our own, killed on drop so a failing test leaves nothing behind.
struct Tmux {
    socket: String,
    session: String,
}

impl Tmux {
    fn run(&self, arguments: &[&str]) -> Output {
        Command::new("tmux")
            .args(["-L", &self.socket])
            .args(arguments)
            .output()
            .expect("tmux starts (is it installed?)")
    }

    fn keys(&self, keys: &[&str]) {
        let mut arguments = vec!["send-keys", "-t", &self.session];
        arguments.extend_from_slice(keys);
        let output = self.run(&arguments);
        assert!(output.status.success(), "send-keys {keys:?}: {output:?}");
    }

    fn screen(&self) -> String {
        let output = self.run(&["capture-pane", "-p", "-t", &self.session]);
        String::from_utf8_lossy(&output.stdout).into_owned()
    }

    /// Wait until the screen satisfies `condition`, up to `limit`; return the last screen either way.
    fn wait_for(&self, limit: Duration, condition: impl Fn(&str) -> bool) -> (bool, String) {
        let started = Instant::now();
        loop {
            let screen = self.screen();
            if condition(&screen) {
                return (true, screen);
            }
            if started.elapsed() > limit {
                return (false, screen);
            }
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

impl Drop for Tmux {
    fn drop(&mut self) {
        let _ = Command::new("tmux")
            .args(["-L", &self.socket, "kill-server"])
            .output();
    }
}

fn scratch_directory() -> PathBuf {
    let directory = std::env::temp_dir().join(format!("tui-tmux-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(directory.join("config")).expect("scratch config directory");
    std::fs::create_dir_all(directory.join("data")).expect("scratch data directory");
    directory
}

fn shell_quote(path: &Path) -> String {
    format!("'{}'", path.display().to_string().replace('\'', r"'\''"))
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
    let tmux = Tmux {
        socket: format!("nao-tui-test-{}", std::process::id()),
        session: "station".into(),
    };
    let started = tmux.run(&[
        "new-session",
        "-d",
        "-s",
        "station",
        "-x",
        "120",
        "-y",
        "40",
        "sh",
        "-c",
        &command,
    ]);
    assert!(started.status.success(), "tmux new-session: {started:?}");

    let (linked, screen) = tmux.wait_for(Duration::from_secs(30), |screen| screen.contains("LINK OK"));
    assert!(linked, "the link did not come up within 30 s:\n{screen}");
    assert!(screen.contains("SIMULATOR"), "{screen}");
    assert!(screen.contains("DISARMED"), "{screen}");

    tmux.keys(&["a"]);
    let (armed, screen) = tmux.wait_for(Duration::from_secs(5), |screen| {
        screen.contains(" ARMED ") && !screen.contains("DISARMED")
    });
    assert!(armed, "arming did not show:\n{screen}");

    tmux.keys(&["w"]);
    // The phase gauge replaces "not walking" once the agent reports a walk phase.
    let (walking, screen) = tmux.wait_for(Duration::from_secs(10), |screen| {
        screen.contains("phase ") && screen.contains(" · period ") && !screen.contains("not walking")
    });
    assert!(walking, "walking did not show (phase gauge):\n{screen}");

    tmux.keys(&["Space"]);
    let (stopped, screen) = tmux.wait_for(Duration::from_secs(5), |screen| {
        screen.contains("EMERGENCY STOP latched on the robot")
    });
    assert!(
        stopped,
        "the emergency stop was not confirmed by the robot:\n{screen}"
    );
    assert!(screen.contains("disarm (clears stop)"), "{screen}");

    tmux.keys(&["?"]);
    let (help, screen) = tmux.wait_for(Duration::from_secs(5), |screen| {
        screen.contains("EMERGENCY STOP: latches")
    });
    assert!(help, "help did not open:\n{screen}");
    tmux.keys(&["?"]);
    let (closed, screen) = tmux.wait_for(Duration::from_secs(5), |screen| {
        !screen.contains("EMERGENCY STOP: latches")
    });
    assert!(closed, "help did not close:\n{screen}");

    // Emergency-stopped is not disarmed, so quitting must ask first; "n" keeps the station running.
    tmux.keys(&["q"]);
    let (asked, screen) = tmux.wait_for(Duration::from_secs(5), |screen| screen.contains("Quit anyway?"));
    assert!(asked, "quit did not ask for confirmation:\n{screen}");
    tmux.keys(&["n"]);
    let (kept, screen) = tmux.wait_for(Duration::from_secs(5), |screen| !screen.contains("Quit anyway?"));
    assert!(
        kept && !status_file.exists(),
        "the station quit without confirmation:\n{screen}"
    );

    tmux.keys(&["q"]);
    let (asked, screen) = tmux.wait_for(Duration::from_secs(5), |screen| screen.contains("Quit anyway?"));
    assert!(asked, "quit did not ask the second time:\n{screen}");
    tmux.keys(&["y"]);

    let deadline = Instant::now() + Duration::from_secs(15);
    while !status_file.exists() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(100));
    }
    let status = std::fs::read_to_string(&status_file).unwrap_or_default();
    assert_eq!(
        status.trim(),
        "exit=0",
        "station did not exit cleanly; screen:\n{}",
        tmux.screen()
    );
    let _ = std::fs::remove_dir_all(&scratch);
}
