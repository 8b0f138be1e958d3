//! What the operator UI costs in the real configuration: the `station` binary in tmux at 120×40 with the
//! loopback simulator in its own process, armed and walking, its threads' CPU read from
//! `/proc/PID/task/TID/stat` over 10 s. The UI is the main thread (it redraws live data at 10 Hz,
//! `station::ui::driver::DATA_INTERVAL`); the control loop, the simulator and the robot core run on
//! `station-control`. A benchmark, not a check (it measures time), so it is ignored in CI:
//!
//! `cargo build -p station --bin station && cargo test -p tests --test ui_cost -- --ignored --nocapture`
//!
//! It prints each thread's share of a core and fails if the UI thread takes more than 5 % of one.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use tests::tmux::{Tmux, shell_quote};

/// The seed that marks this run's station among the machine's processes.
const SEED: &str = "424242";
/// How long the threads are measured.
const WINDOW: Duration = Duration::from_secs(10);
/// The UI thread's budget, share of one core.
const UI_BUDGET: f64 = 0.05;

/// Clock ticks per second of `/proc` times (`getconf CLK_TCK`; 100 on every Linux this runs on).
fn ticks_per_second() -> f64 {
    std::process::Command::new("getconf")
        .arg("CLK_TCK")
        .output()
        .ok()
        .and_then(|output| String::from_utf8(output.stdout).ok())
        .and_then(|text| text.trim().parse().ok())
        .unwrap_or(100.0)
}

/// The station started by this test: the process whose command line names the binary and [`SEED`].
fn find_station(binary: &Path) -> Option<u32> {
    let name = binary.to_string_lossy().into_owned();
    std::fs::read_dir("/proc").ok()?.flatten().find_map(|entry| {
        let pid: u32 = entry.file_name().to_str()?.parse().ok()?;
        let command = std::fs::read(entry.path().join("cmdline")).ok()?;
        let arguments: Vec<String> = command
            .split(|byte| *byte == 0)
            .map(|part| String::from_utf8_lossy(part).into_owned())
            .collect();
        (arguments.first() == Some(&name) && arguments.iter().any(|argument| argument == SEED)).then_some(pid)
    })
}

/// Every thread's name and CPU ticks (user + system).
fn thread_ticks(pid: u32) -> Vec<(u32, String, u64)> {
    let Ok(tasks) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return Vec::new();
    };
    tasks
        .flatten()
        .filter_map(|task| {
            let tid: u32 = task.file_name().to_str()?.parse().ok()?;
            let stat = std::fs::read_to_string(task.path().join("stat")).ok()?;
            // The name is in parentheses and may hold spaces; the fields after it are fixed.
            let open = stat.find('(')?;
            let close = stat.rfind(')')?;
            let name = stat[open + 1..close].to_owned();
            let fields: Vec<&str> = stat[close + 2..].split(' ').collect();
            let user: u64 = fields.get(11)?.parse().ok()?;
            let system: u64 = fields.get(12)?.parse().ok()?;
            Some((tid, name, user + system))
        })
        .collect()
}

fn scratch() -> PathBuf {
    let directory = std::env::temp_dir().join(format!("ui-cost-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(directory.join("config")).expect("scratch config directory");
    std::fs::create_dir_all(directory.join("data")).expect("scratch data directory");
    directory
}

#[test]
#[ignore = "a benchmark: measures CPU time; run with --ignored --nocapture"]
fn the_ui_thread_takes_at_most_five_percent_of_a_core_while_the_robot_walks() {
    let station = tests::binary("station").expect("build the station binary first");
    let scratch = scratch();
    let command = format!(
        "env HOME={home} XDG_CONFIG_HOME={config} XDG_DATA_HOME={data} {station} --terrain flat --seed {SEED}",
        home = shell_quote(&scratch),
        config = shell_quote(&scratch.join("config")),
        data = shell_quote(&scratch.join("data")),
        station = shell_quote(&station),
    );
    let tmux = Tmux::start("nao-ui-cost", 120, 40, &command).expect("tmux session");
    let (ready, _, screen) = tmux.wait_for(Duration::from_secs(30), |screen| screen.contains("LOCAL SIM"));
    assert!(ready, "the station did not start:\n{screen}");
    tmux.keys(&["a"]).expect("arm");
    let (armed, _, screen) = tmux.wait_for(Duration::from_secs(10), |screen| screen.contains(" ARMED "));
    assert!(armed, "{screen}");
    std::thread::sleep(Duration::from_secs(2));
    tmux.keys(&["w"]).expect("walk");
    let (walking, _, screen) = tmux.wait_for(Duration::from_secs(10), |screen| screen.contains("phase "));
    assert!(walking, "{screen}");
    let pid = find_station(&station).expect("the station process");

    let before = thread_ticks(pid);
    let started = Instant::now();
    std::thread::sleep(WINDOW);
    let after = thread_ticks(pid);
    let elapsed = started.elapsed().as_secs_f64();
    let ticks = ticks_per_second();
    let share = |tid: u32| {
        let at = |sample: &[(u32, String, u64)]| {
            sample
                .iter()
                .find(|(id, _, _)| *id == tid)
                .map_or(0, |(_, _, ticks)| *ticks)
        };
        (at(&after) - at(&before).min(at(&after))) as f64 / ticks / elapsed
    };
    let mut total = 0.0;
    let mut ui = None;
    for (tid, name, _) in &after {
        let fraction = share(*tid);
        total += fraction;
        println!(
            "thread {name:<16} (tid {tid}): {:5.1} % of a core",
            fraction * 100.0
        );
        if *tid == pid {
            ui = Some(fraction);
        }
    }
    println!(
        "whole station process: {:5.1} % of a core over {elapsed:.1} s",
        total * 100.0
    );
    tmux.keys(&["Space"]).expect("stop");
    tmux.keys(&["d"]).expect("disarm");
    tmux.keys(&["q"]).expect("quit");
    let ui = ui.expect("the main (UI) thread");
    println!(
        "UI thread (main): {:.1} % of a core (budget {:.0} %)",
        ui * 100.0,
        UI_BUDGET * 100.0
    );
    assert!(
        ui <= UI_BUDGET,
        "the UI thread took {:.1} % of a core",
        ui * 100.0
    );
}
