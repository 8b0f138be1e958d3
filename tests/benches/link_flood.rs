//! The link under attack, measured: the real `agent` with a running station session, while an independent
//! attacker (aioquic, `tests/python/quic_flood.py`) sends 1,000 unanswered QUIC Initials per second and
//! completes 100 handshakes per second with a certificate the agent has never paired with. A second paired
//! station connects 20 times in a row. Reported: its connect times (p50, max; target ≤ 1 s each), the
//! running session's heartbeat round trip (p99; target < 5 ms), and the agent's memory before, at the end
//! and at its peak (bounded). `cargo bench -p tests --bench link_flood` (builds the agent first:
//! `cargo build --release --bins`).

#[path = "../tests/link_support/mod.rs"]
mod link_support;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use link::{ControlState, Identity, Role, TrustStore};
use link_support::{connect, scratch_directory, spawn_agent, wait_until};

const CONNECTS: usize = 20;
const INITIALS_PER_SECOND: u32 = 1000;
const REFUSED_PER_SECOND: u32 = 100;

fn memory_kib(pid: u32, field: &str) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    status
        .lines()
        .find(|line| line.starts_with(field))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()
}

fn milliseconds(duration: Duration) -> f64 {
    duration.as_secs_f64() * 1e3
}

fn main() {
    if std::env::args().any(|argument| argument == "--list") {
        println!("link_flood: bench");
        return;
    }
    let directory = scratch_directory("flood-bench");
    let agent_identity = Identity::load_or_generate(&directory, Role::Agent).expect("agent identity");
    let session_station = Identity::generate(Role::Station).expect("identity");
    let connecting_station = Identity::generate(Role::Station).expect("identity");
    TrustStore::with([session_station.fingerprint(), connecting_station.fingerprint()])
        .save(&directory, Role::Station)
        .expect("trust");
    let agent = spawn_agent(&["--body", "stand-in"], &directory);
    let pid = agent.child.id();
    let session = connect(
        agent.address,
        &session_station,
        agent_identity.fingerprint(),
        false,
    );
    assert_eq!(
        session.wait_for_handshake(Duration::from_secs(5)),
        ControlState::Allowed
    );
    std::thread::sleep(Duration::from_secs(2));
    let rss_before = memory_kib(pid, "VmRSS:");
    let quiet_rtt = session.statistics().health.round_trip;

    let flood_seconds = 30;
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/python/quic_flood.py");
    let mut flood = Command::new("python3")
        .arg(script)
        .arg(agent.address.ip().to_string())
        .arg(agent.address.port().to_string())
        .args(["--rate", &INITIALS_PER_SECOND.to_string(), "--pregenerate"])
        .args(["--refused-rate", &REFUSED_PER_SECOND.to_string()])
        .args(["--seconds", &flood_seconds.to_string()])
        // An attacker is another host on the robot's network, not the station's own address.
        .args(["--source", "127.0.0.2"])
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("python3 runs the flood (pip install -r ci/requirements.txt)");
    let mut lines = BufReader::new(flood.stdout.take().expect("stdout")).lines();
    eprintln!("link_flood: the attacker builds its Initials first …");
    let ready = lines.next().and_then(Result::ok);
    assert_eq!(ready.as_deref(), Some("READY"), "the flood did not start");
    let flood_started = Instant::now();
    std::thread::sleep(Duration::from_secs(3));

    let mut times = Vec::new();
    for _ in 0..CONNECTS {
        let started = Instant::now();
        let link = connect(
            agent.address,
            &connecting_station,
            agent_identity.fingerprint(),
            false,
        );
        let joined = wait_until(Duration::from_secs(5), || {
            link.control() != ControlState::NotConnected
        });
        times.push(started.elapsed());
        assert!(joined, "the paired station was kept out");
        drop(link);
    }
    let during = session.statistics();
    let rss_end = memory_kib(pid, "VmRSS:");
    let rss_peak = memory_kib(pid, "VmHWM:");
    let remaining = Duration::from_secs(flood_seconds).saturating_sub(flood_started.elapsed());
    std::thread::sleep(remaining);
    let report = lines.next().and_then(Result::ok).unwrap_or_default();
    let _ = flood.wait();
    times.sort();
    let rtt = during.health.round_trip;
    println!("link_flood: attacker {report}");
    println!(
        "link_flood: {CONNECTS} paired connects during {INITIALS_PER_SECOND} unanswered Initials/s and \
         {REFUSED_PER_SECOND} refused handshakes/s: p50 {:.0} ms, max {:.0} ms (target ≤ 1000 ms each)",
        milliseconds(times[CONNECTS / 2]),
        milliseconds(times[CONNECTS - 1])
    );
    println!(
        "link_flood: running session's heartbeat round trip: quiet p99 {:.2} ms; during the flood median \
         {:.2} ms, p99 {:.2} ms (target < 5 ms), heartbeat loss {:.1} %",
        quiet_rtt.map_or(f64::NAN, |trip| milliseconds(trip.p99)),
        rtt.map_or(f64::NAN, |trip| milliseconds(trip.median)),
        rtt.map_or(f64::NAN, |trip| milliseconds(trip.p99)),
        during.health.heartbeat_loss_percent
    );
    println!(
        "link_flood: agent memory: RSS {} KiB before, {} KiB at the end of the connects, peak {} KiB",
        rss_before.unwrap_or(0),
        rss_end.unwrap_or(0),
        rss_peak.unwrap_or(0)
    );
    drop(session);
}
