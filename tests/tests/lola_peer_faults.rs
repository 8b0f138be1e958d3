//! The real `agent --body lola` against an independent LoLA peer (`tests/python/lola_peer.py`, written from
//! the `nao_lola` reference client's message definitions, not from this project's codec), one fault per
//! test, each on a standing robot with stiff legs:
//!
//! - after the fault, at least 98 % of the frames LoLA sends get an answer within 50 ms, and every answer
//!   decodes in the peer as a full 11-key reference control frame;
//! - then the station is dropped, and the robot is seated with stiffness 0 within 3 s of that.
//!
//! The cases are: one frame with an extra key, one with a missing key, one truncated, statuses as floats,
//! a frame split in two writes, a 3 s LoLA restart, a 700 ms stall, 100 Hz, and 50 ms gaps.
//! Each case prints its figures (frames answered, reply latency p50/p99, time to seated) for the docs.
#![allow(clippy::panic)] // Test plumbing fails the test loudly.

mod link_support;

use std::io::{BufRead, BufReader, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use link::ControlState;
use link_support::{connect, paired, spawn_agent};
use protocol::{Command as StationCommand, Reply};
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

/// Run one fault on a standing robot, then drop the station; check and print the figures.
fn fault_case(fault: &str, settle: Duration) {
    let (mut peer, agent, station) = standing_robot(fault);
    peer.say("mark standing");
    peer.say(&format!("fault {fault}"));
    std::thread::sleep(settle);
    peer.say("mark station_lost");
    drop(station);
    std::thread::sleep(Duration::from_millis(3600));
    let report = peer.report();
    drop(agent);

    let replies = report["replies"].as_array().expect("replies");
    let markers = &report["markers"];
    let standing = number(markers, "standing");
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
        "{fault}: {not_full} replies were not full 11-key frames"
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
    let answered = number(summary, "fraction_answered");
    assert_eq!(summary["all_full"], Value::Bool(true), "{fault}: {summary}");
    let p50 = number(summary, "latency_p50_ms");
    let p99 = number(summary, "latency_p99_ms");
    assert!(
        answered >= 0.98,
        "{fault}: {:.1} % of the frames after the fault were answered, not 98 %",
        answered * 100.0
    );

    // Seated with stiffness 0 within 3 s of the station's loss, and stiff until the sit began.
    let seated = replies
        .iter()
        .filter(|reply| number(reply, "t") > lost)
        .find(|reply| number(reply, "leg_stiffness_max") == 0.0)
        .map(|reply| number(reply, "t") - lost);
    let seated = seated.unwrap_or_else(|| panic!("{fault}: never seated after the station was lost"));
    assert!(
        seated <= 3.0,
        "{fault}: seated {seated:.2} s after the station was lost"
    );
    println!(
        "LOLA-FAULT {fault}: {:.1} % of frames answered after the fault (p50 {p50:.2} ms, p99 {p99:.2} ms), \
         seated with stiffness 0 {seated:.2} s after the station was lost",
        answered * 100.0
    );
}

/// The cases run one after another: each is a real-time agent and a real-time peer, and two at once on a
/// 2-core CI machine would measure the machine, not the agent.
#[test]
fn every_lola_fault_is_survived_on_a_standing_robot() {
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
    for (fault, settle_ms) in cases {
        fault_case(fault, Duration::from_millis(settle_ms));
    }
}

/// SIGTERM on a standing robot: the agent sits it down, relaxes it and exits within 4 s.
#[test]
fn sigterm_sits_the_robot_down_relaxes_it_and_exits() {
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
