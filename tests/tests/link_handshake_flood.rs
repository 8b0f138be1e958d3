//! Nobody locks the operator out: while an independent QUIC client (aioquic, `tests/python/quic_flood.py`)
//! sends 300 unanswered Initials a second to a real `agent` process, a paired station connects within 1 s,
//! 10 times in a row, because handshakes proceed concurrently, bounded, with a QUIC Retry under load and a
//! 1 s timeout (`link::HandshakeLimits`). Before that, the agent awaited each handshake in turn and one
//! unanswered Initial blocked every new connection for up to 3 s.

mod link_support;

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use link::ControlState;
use link_support::{connect, paired, spawn_agent};

const CONNECTS: usize = 10;
const BUDGET: Duration = Duration::from_secs(1);

#[test]
fn a_paired_station_connects_within_a_second_during_an_initial_flood() {
    let pairing = paired("flood");
    let agent = spawn_agent(&["--body", "stand-in"], &pairing.agent_directory);
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/python/quic_flood.py");
    let mut flood = Command::new("python3")
        .arg(script)
        .arg(agent.address.ip().to_string())
        .arg(agent.address.port().to_string())
        .args(["--rate", "300", "--seconds", "30"])
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("python3 runs the flood (pip install -r ci/requirements.txt)");
    let mut lines = BufReader::new(flood.stdout.take().expect("stdout")).lines();
    let ready = lines.next().and_then(Result::ok);
    assert_eq!(ready.as_deref(), Some("READY"), "the flood did not start");
    // Let the flood fill whatever it can fill before the station comes.
    std::thread::sleep(Duration::from_secs(2));

    let mut times = Vec::new();
    for _ in 0..CONNECTS {
        let started = Instant::now();
        let link = connect(agent.address, &pairing.station, pairing.agent, false);
        // In control, not merely connected: right after the previous connect's close, the agent may
        // briefly see that one as alive and admit this one read-only until the close arrives.
        let in_control =
            link_support::wait_until(Duration::from_secs(5), || link.control() == ControlState::Allowed);
        times.push(started.elapsed());
        assert!(in_control, "the station was kept out: {:?}", link.control());
        drop(link);
    }
    let _ = flood.kill();
    let _ = flood.wait();
    times.sort();
    println!(
        "HANDSHAKE-FLOOD: {CONNECTS} paired connects during 300 unanswered Initials/s: p50 {:.0} ms, max \
         {:.0} ms",
        times[CONNECTS / 2].as_secs_f64() * 1e3,
        times[CONNECTS - 1].as_secs_f64() * 1e3
    );
    assert!(
        times[CONNECTS - 1] <= BUDGET,
        "a paired connect took {:?} during the flood (budget {BUDGET:?}): {times:?}",
        times[CONNECTS - 1]
    );
    drop(agent);
}
