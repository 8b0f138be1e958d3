//! The real `agent --body lola` against an independent LoLA peer (`tests/python/lola_peer.py`, written from
//! the `nao_lola` reference client's message definitions, not from this project's codec), one fault per
//! test, each on a standing robot with stiff legs:
//!
//! - in the 5 s after the fault (which take in the walk and the station's loss below), at least 98 % of
//!   the frames LoLA sends get an answer before LoLA's next frame, and every answer
//!   decodes in the peer as a full 11-key reference control frame;
//! - then the robot walks, the station is dropped mid-walk, and the walk stops (the chest turns to the
//!   failsafe's yellow) within 0.5 s and the robot is seated with stiffness 0 within 3 s of that.
//!
//! The cases are: one frame with an extra key, one with a missing key, one truncated, statuses as floats,
//! a frame split in two writes, a 3 s LoLA restart, a 700 ms stall, 100 Hz, and 50 ms gaps.
//! Each case prints its figures (frames answered, reply latency p50/p99, walk stopped, seated), and the
//! test ends with them as one table (`cargo test -p tests --test lola_peer_faults -- --nocapture`).
#![allow(clippy::panic)] // Test plumbing fails the test loudly.

mod link_support;

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::{Mutex, mpsc};
use std::time::Duration;

use link::ControlState;
use link_support::{connect, paired, spawn_agent};
use protocol::{Command as StationCommand, GaitTag, HipCorrection, Reply, StationDatagram, WalkProgram};
use serde_json::Value;

/// The peer process, with its stdin for commands and its stdout for the report.
struct Peer {
    child: Child,
    stdin: ChildStdin,
    lines: mpsc::Receiver<String>,
}

impl Peer {
    fn start(socket: &std::path::Path) -> Peer {
        let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("python/lola_peer.py");
        let mut child = Command::new("python3")
            .arg(script)
            .arg("--socket")
            .arg(socket)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("python3 runs the LoLA peer");
        let stdin = child.stdin.take().expect("stdin");
        let stdout = child.stdout.take().expect("stdout");
        let (sender, lines) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines().map_while(Result::ok) {
                if sender.send(line).is_err() {
                    break;
                }
            }
        });
        let ready = lines
            .recv_timeout(Duration::from_secs(10))
            .expect("the peer starts");
        assert_eq!(ready.trim(), "READY");
        Peer { child, stdin, lines }
    }

    fn say(&mut self, command: &str) {
        writeln!(self.stdin, "{command}").expect("peer stdin");
        self.stdin.flush().expect("peer stdin");
    }

    fn report(mut self) -> Value {
        self.say("end");
        let line = self
            .lines
            .recv_timeout(Duration::from_secs(20))
            .expect("the peer reports");
        let _ = self.child.wait();
        serde_json::from_str(&line).expect("the report is JSON")
    }
}

fn number(value: &Value, key: &str) -> f64 {
    value
        .get(key)
        .and_then(Value::as_f64)
        .unwrap_or_else(|| panic!("`{key}` in {value}"))
}

/// Held by each test for its whole run. The test harness runs the tests of this file on parallel threads,
/// and each is a real-time agent with a real-time peer: two at once on a 2-core machine measure the machine,
/// not the agent (a SIGTERM case running beside the first fault cases made 3 % of their replies miss the
/// cycle).
static ONE_REAL_TIME_CASE_AT_A_TIME: Mutex<()> = Mutex::new(());

/// A peer, the real agent on it and an armed station: after this the robot stands with stiff legs.
fn standing_robot(name: &str) -> (Peer, link_support::AgentProcess, link::BlockingStationLink) {
    let pairing = paired(&format!("lola-peer-{name}"));
    let socket = pairing.agent_directory.join("robocup");
    let peer = Peer::start(&socket);
    let agent = spawn_agent(
        &["--body", "lola", "--lola-socket", socket.to_str().expect("path")],
        &pairing.agent_directory,
    );
    let station = connect(agent.address, &pairing.station, pairing.agent, false);
    assert_eq!(
        station.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    assert!(matches!(
        station.command(StationCommand::Arm).expect("reply"),
        Reply::Ack { .. }
    ));
    // Standing up takes 1.5 s, and the stiffness ramp 0.4 s; then the legs are at full stiffness.
    std::thread::sleep(Duration::from_millis(2200));
    (peer, agent, station)
}

/// The paper's slow gait, which any test machine keeps up with.
fn gait() -> WalkProgram {
    WalkProgram::Gait {
        tag: GaitTag::Flat,
        parameters: control::gait::parameters::paper_parameters(),
    }
}

/// How long the robot walks after the fault, before the station goes.
const WALK: Duration = Duration::from_millis(1200);

/// The chest colour a failsafe shows (docs/agent.md: yellow, "a failsafe has taken over").
fn chest_is_failsafe(reply: &Value) -> bool {
    let chest = |index: usize| reply["chest"][index].as_f64().unwrap_or(-1.0);
    chest(0) > 0.9 && chest(1) > 0.9 && chest(2) < 0.1
}

/// One case's figures, for the table.
struct CaseFigures {
    fault: &'static str,
    frames: u64,
    answered: u64,
    p50: f64,
    p99: f64,
    walk_stopped: f64,
    seated: f64,
}

/// Run one fault on a standing robot with stiff legs, then walk, then drop the station mid-walk; check
/// and return the figures.
fn fault_case(fault: &'static str, settle: Duration) -> CaseFigures {
    let (mut peer, agent, station) = standing_robot(fault);
    peer.say("mark standing");
    peer.say(&format!("fault {fault}"));
    std::thread::sleep(settle);
    // Walk, keeping the walk alive as the station does (a correction every 20 ms, valid for 150 ms).
    assert!(
        matches!(
            station
                .command(StationCommand::SetWalkProgram(gait()))
                .expect("reply"),
            Reply::Ack { .. }
        ),
        "{fault}: the walk was refused after the fault"
    );
    peer.say("mark walking");
    let walking = std::time::Instant::now();
    let mut sequence = 0;
    while walking.elapsed() < WALK {
        sequence += 1;
        let _ = station.send_datagram(&StationDatagram::Correction {
            sequence,
            correction: HipCorrection::default(),
            valid_for_ms: 150,
        });
        std::thread::sleep(Duration::from_millis(20));
    }
    peer.say("mark station_lost");
    drop(station);
    std::thread::sleep(Duration::from_millis(3600));
    let report = peer.report();
    drop(agent);

    let replies = report["replies"].as_array().expect("replies");
    let markers = &report["markers"];
    let standing = number(markers, "standing");
    let walk_started = number(markers, "walking");
    let lost = number(markers, "station_lost");
    let errors = report["decode_errors"].as_array().map_or(0, Vec::len);
    assert_eq!(
        errors, 0,
        "{fault}: replies the peer could not decode: {}",
        report["decode_errors"]
    );
    let not_full = replies
        .iter()
        .filter(|reply| reply["full"] != Value::Bool(true))
        .count();
    assert_eq!(
        not_full, 0,
        "{fault}: {not_full} replies were not full 11-key reference control frames"
    );

    // A standing robot with stiff legs before the fault.
    let before: Vec<&Value> = replies
        .iter()
        .filter(|reply| {
            let t = number(reply, "t");
            t > standing - 0.3 && t < standing
        })
        .collect();
    assert!(!before.is_empty(), "{fault}: no replies before the fault");
    assert!(
        before
            .iter()
            .all(|reply| number(reply, "leg_stiffness_min") >= 0.9),
        "{fault}: the legs were not stiff before the fault"
    );

    let summary = report["summary"]["per_fault"]
        .as_array()
        .and_then(|faults| faults.iter().find(|entry| entry["name"] == fault))
        .unwrap_or_else(|| panic!("{fault}: no summary in {}", report["summary"]));
    assert_eq!(
        summary["window_complete"],
        Value::Bool(true),
        "{fault}: {summary}"
    );
    let answered = number(summary, "fraction_answered");
    assert_eq!(summary["all_full"], Value::Bool(true), "{fault}: {summary}");
    let p50 = number(summary, "latency_p50_ms");
    let p99 = number(summary, "latency_p99_ms");
    assert!(
        answered >= 0.98,
        "{fault}: {:.1} % of the frames in the 5 s after the fault were answered within 50 ms, not 98 %",
        answered * 100.0
    );

    // The robot walked: the legs moved while the station kept the walk alive (so the stop below is a real
    // stop), and the chest did not show a failsafe. Leg joints are 8..=17 in LoLA's order.
    let during: Vec<&Value> = replies
        .iter()
        .filter(|reply| {
            let t = number(reply, "t");
            t > walk_started + 0.3 && t < lost
        })
        .collect();
    let joint = |reply: &Value, index: usize| reply["position"][index].as_f64().unwrap_or(f64::NAN);
    let moved = (8..=17)
        .map(|index| {
            let (low, high) = during.iter().fold((f64::MAX, f64::MIN), |(low, high), reply| {
                (low.min(joint(reply, index)), high.max(joint(reply, index)))
            });
            high - low
        })
        .fold(0.0, f64::max);
    assert!(
        moved > 0.02,
        "{fault}: no leg joint moved more than {moved:.3} rad while walking: the robot did not walk"
    );
    assert!(
        !during.iter().any(|reply| chest_is_failsafe(reply)),
        "{fault}: a failsafe took over while the station kept the walk alive"
    );

    // Walking stopped (the failsafe's chest colour: holding a stand) within 0.5 s of the station's loss,
    // and seated with stiffness 0 within 3 s, stiff until the sit began.
    let after = |reply: &&Value| number(reply, "t") > lost;
    let walk_stopped = replies
        .iter()
        .filter(after)
        .find(|reply| chest_is_failsafe(reply))
        .map(|reply| number(reply, "t") - lost)
        .unwrap_or_else(|| panic!("{fault}: walking never stopped after the station was lost"));
    assert!(
        walk_stopped <= 0.5,
        "{fault}: walking stopped {walk_stopped:.2} s after the station was lost, not within 0.5 s"
    );
    let seated = replies
        .iter()
        .filter(after)
        .find(|reply| number(reply, "leg_stiffness_max") == 0.0)
        .map(|reply| number(reply, "t") - lost)
        .unwrap_or_else(|| panic!("{fault}: never seated after the station was lost"));
    assert!(
        seated <= 3.0,
        "{fault}: seated {seated:.2} s after the station was lost, not within 3 s"
    );
    let figures = CaseFigures {
        fault,
        frames: number(summary, "frames_sent") as u64,
        answered: number(summary, "frames_answered_within_50ms") as u64,
        p50,
        p99,
        walk_stopped,
        seated,
    };
    println!("LOLA-FAULT {}", row(&figures));
    figures
}

/// One row of the table.
fn row(figures: &CaseFigures) -> String {
    format!(
        "| {} | {}/{} ({:.1} %) | {:.2} | {:.2} | {:.2} | {:.2} |",
        figures.fault,
        figures.answered,
        figures.frames,
        100.0 * figures.answered as f64 / figures.frames.max(1) as f64,
        figures.p50,
        figures.p99,
        figures.walk_stopped,
        figures.seated
    )
}

/// The cases run one after another: each is a real-time agent and a real-time peer, and two at once on a
/// 2-core CI machine would measure the machine, not the agent.
#[test]
fn every_lola_fault_is_survived_on_a_standing_robot() {
    let _alone = ONE_REAL_TIME_CASE_AT_A_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let cases = [
        ("extra_key", 2500),
        ("missing_key", 2500),
        ("truncated", 2500),
        ("float_status", 2500),
        ("split_write", 2500),
        ("restart_3s", 5500),
        ("stall_700ms", 3000),
        ("rate_100hz", 4500),
        ("gaps_50ms", 4500),
    ];
    let rows: Vec<String> = cases
        .into_iter()
        .map(|(fault, settle_ms)| row(&fault_case(fault, Duration::from_millis(settle_ms))))
        .collect();
    println!(
        "\nLoLA fault cases (frames answered within 50 ms in the 5 s after the fault; walking stopped and \
         seated with stiffness 0, s after the station's loss)\n\
         | case | frames answered | p50 ms | p99 ms | walk stopped s | seated s |\n|---|---|---|---|---|---|"
    );
    for line in rows {
        println!("{line}");
    }
}

/// SIGTERM on a standing robot: the agent sits it down, relaxes it and exits within 4 s.
#[test]
fn sigterm_sits_the_robot_down_relaxes_it_and_exits() {
    let _alone = ONE_REAL_TIME_CASE_AT_A_TIME
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    let (mut peer, mut agent, _station) = standing_robot("sigterm");
    peer.say("mark sigterm");
    let signalled = std::time::Instant::now();
    let status = Command::new("kill")
        .args(["-TERM", &agent.child.id().to_string()])
        .status()
        .expect("kill");
    assert!(status.success());
    let exited = link_support::wait_until(Duration::from_secs(6), || {
        matches!(agent.child.try_wait(), Ok(Some(_)))
    });
    let exit_time = signalled.elapsed().as_secs_f64();
    assert!(
        exited && exit_time <= 4.0,
        "the agent took {exit_time:.2} s to exit"
    );
    let report = peer.report();
    let replies = report["replies"].as_array().expect("replies");
    let mark = number(&report["markers"], "sigterm");
    let after: Vec<&Value> = replies.iter().filter(|reply| number(reply, "t") > mark).collect();
    let last = after.last().expect("replies after the signal");
    assert_eq!(number(last, "leg_stiffness_max"), 0.0, "the robot was left stiff");
    // Knees bent as in the sit pose (2.1 rad) before the stiffness went.
    let knee = |reply: &Value| reply["position"][10].as_f64().unwrap_or(0.0);
    let relaxed_at = after
        .iter()
        .position(|reply| number(reply, "leg_stiffness_max") == 0.0)
        .expect("relaxed");
    assert!(relaxed_at > 0, "relaxed without sitting first");
    assert!(
        knee(after[relaxed_at - 1]) > 1.9,
        "the knees were at {:.2} rad, not seated, when the stiffness went",
        knee(after[relaxed_at - 1])
    );
    println!(
        "SIGTERM: seated and relaxed {:.2} s after the signal, agent exited after {exit_time:.2} s",
        number(after[relaxed_at], "t") - mark
    );
}
