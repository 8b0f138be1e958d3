//! The fleet-wide emergency stop on loopback: four real `agent` processes (stand-in bodies), each armed
//! through the fleet board's links ([`station::fleet::monitor::Fleet`]); one stop reaches all four, each
//! acknowledges and latches within the board's confirmation time, and the latch holds: `Arm` is refused,
//! and a second station connected to each robot sees it stopped. Each robot records to its own file,
//! named after it; Python's `mcap` reads each and finds the robot's frames, the latch among them.

mod link_support;

use std::path::Path;
use std::time::{Duration, Instant};

use link::{Identity, Role, TrustStore};
use protocol::{ArmState, Command, Reply};
use station::fleet::Inventory;
use station::fleet::board::{LinkCell, StopCell};
use station::fleet::monitor::{Fleet, STOP_CONFIRM_TIMEOUT};

const ROBOTS: usize = 4;

#[test]
fn one_stop_latches_every_robot_and_each_acknowledges() {
    let station = Identity::generate(Role::Station).expect("station identity");
    let mut agents = Vec::new();
    let mut fingerprints = Vec::new();
    let mut inventory = String::new();
    for index in 0..ROBOTS {
        let directory = link_support::scratch_directory(&format!("fleet-stop-{index}"));
        let agent = Identity::load_or_generate(&directory, Role::Agent).expect("agent identity");
        TrustStore::with([station.fingerprint()])
            .save(&directory, Role::Station)
            .expect("trust");
        let process = link_support::spawn_agent(&["--body", "stand-in"], &directory);
        inventory.push_str(&format!(
            "[[robot]]\nname = \"nao-{index}\"\nhost = \"127.0.0.1\"\nagent_port = {}\n",
            process.address.port()
        ));
        fingerprints.push(agent.fingerprint());
        agents.push(process);
    }
    let inventory = Inventory::parse(&inventory, Path::new("robots.toml")).expect("inventory");
    let mut fleet = Fleet::connect(
        &inventory.robots,
        &station,
        &TrustStore::with(fingerprints.clone()),
    )
    .expect("fleet links");
    let record_dir = link_support::scratch_directory("fleet-stop-recordings");
    fleet.start_recordings(Some(&record_dir));
    let mut board = fleet.board();
    let up = link_support::wait_until(Duration::from_secs(10), || {
        fleet.tick(None);
        fleet.sample(&mut board, None);
        std::thread::sleep(Duration::from_millis(50));
        board
            .rows
            .iter()
            .all(|row| row.link == LinkCell::Up && row.arm.is_some())
    });
    assert!(
        up,
        "every robot connects with this station in control: {:?}",
        board.rows
    );
    for robot in fleet.robots() {
        let reply = robot.link.command(Command::Arm).expect("arm delivered");
        assert!(
            matches!(reply, Reply::Ack { .. }),
            "{} arms: {reply:?}",
            robot.entry.name
        );
    }
    let armed = link_support::wait_until(Duration::from_secs(5), || {
        fleet.tick(None);
        fleet.sample(&mut board, None);
        board.rows.iter().all(|row| row.arm == Some(ArmState::Armed))
    });
    assert!(armed, "{:?}", board.rows);

    let pressed = Instant::now();
    fleet.stop_all();
    let settled = link_support::wait_until(STOP_CONFIRM_TIMEOUT + Duration::from_secs(1), || {
        fleet
            .stop_states()
            .iter()
            .all(|stop| !matches!(stop, StopCell::Sent | StopCell::Idle))
    });
    let all_settled = pressed.elapsed();
    assert!(
        settled,
        "every robot answered the stop: {:?}",
        fleet.stop_states()
    );
    let mut latencies = Vec::new();
    for (robot, stop) in fleet.robots().iter().zip(fleet.stop_states()) {
        match stop {
            StopCell::Latched { after_ms } => latencies.push(after_ms),
            other => panic!("{} is not confirmed stopped: {other:?}", robot.entry.name),
        }
    }
    let slowest = latencies.iter().copied().max().unwrap_or(u64::MAX);
    eprintln!(
        "fleet stop: {ROBOTS} robots latched after {latencies:?} ms (all settled after {all_settled:?})"
    );
    assert!(
        slowest <= u64::try_from(STOP_CONFIRM_TIMEOUT.as_millis()).unwrap_or(u64::MAX),
        "each robot latched within the confirmation time: {latencies:?}"
    );

    // The latch holds: Arm is refused on every robot, and another station sees each stopped.
    for ((robot, agent), fingerprint) in fleet.robots().iter().zip(&agents).zip(&fingerprints) {
        let reply = robot.link.command(Command::Arm).expect("arm delivered");
        assert!(
            matches!(reply, Reply::Nack { .. }),
            "{} refuses Arm while latched: {reply:?}",
            robot.entry.name
        );
        // Observe-only: it reads the frames without taking part in control.
        let watcher = link_support::connect(agent.address, &station, *fingerprint, true);
        let seen = link_support::wait_until(Duration::from_secs(3), || {
            watcher
                .latest_frame()
                .is_some_and(|frame| frame.agent.arm == ArmState::EmergencyStopped)
        });
        assert!(
            seen,
            "{} is seen latched by a second connection",
            robot.entry.name
        );
    }

    // Each robot's own file, named after it, read by the independent reader.
    std::thread::sleep(Duration::from_millis(200));
    let files: Vec<_> = fleet
        .finish_recordings()
        .into_iter()
        .map(|outcome| outcome.expect("each recording finishes"))
        .collect();
    assert_eq!(files.len(), ROBOTS, "{files:?}");
    for (index, file) in files.iter().enumerate() {
        let name = file
            .file_name()
            .and_then(|name| name.to_str())
            .unwrap_or_default();
        assert!(
            name.contains(&format!("nao-{index}")),
            "named after the robot: {name}"
        );
        let (valid, report) = tests::python_mcap_check(&[file.as_path()]);
        assert!(valid, "{report}");
        let counted = std::process::Command::new("python3")
            .arg("-c")
            .arg(COUNT_FRAMES)
            .arg(file)
            .output()
            .expect("python3");
        let text = String::from_utf8_lossy(&counted.stdout);
        let mut numbers = text
            .split_whitespace()
            .filter_map(|word| word.parse::<u64>().ok());
        let (frames, latched) = (numbers.next().unwrap_or(0), numbers.next().unwrap_or(0));
        eprintln!("{name}: {frames} frames, {latched} latched");
        assert!(
            frames >= 20,
            "{name}: {text}{}",
            String::from_utf8_lossy(&counted.stderr)
        );
        assert!(latched >= 1, "{name} records the latch: {text}");
    }
}

/// Python's `mcap`: how many sensor frames a file holds, and how many show the emergency-stop latch.
const COUNT_FRAMES: &str = r#"
import json, sys
from mcap.reader import make_reader
frames = latched = 0
with open(sys.argv[1], "rb") as f:
    for schema, channel, message in make_reader(f).iter_messages(topics=["/robot/sensors"]):
        frames += 1
        if str(json.loads(message.data)["agent"]["arm"]).replace("_", "").lower() == "emergencystopped":
            latched += 1
print(frames, latched)
"#;
