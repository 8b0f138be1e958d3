//! The fleet at scale, an experiment (ignored in CI; docs/experiments/fleet-scale.md has the figures):
//! six real agents on loopback, each on its own simulated body (`--body sim --no-pushes --rigid-arms`), monitored by
//! the fleet board's links in this process, which acts as the station. Every 5 s all six are armed and
//! stopped with one fleet stop, then disarmed. At the end: each agent's missed cycles (from its status
//! file) against a single agent run alone for the same time, the heartbeat RTT p99 to each, the stop's
//! latency (key to latched frame) p50/p99 over all stops and robots, this process's CPU and RSS, and the
//! sensor bytes per second per robot measured from the frame rate and the encoded frame size.
//!
//! `FLEET_SCALE_SECONDS=120 cargo test -p tests --test fleet_scale -- --ignored --nocapture`

mod link_support;

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use link::{Identity, Role, TrustStore};
use protocol::{AgentDatagram, Command};
use station::fleet::Inventory;
use station::fleet::board::{LinkCell, StopCell};
use station::fleet::monitor::Fleet;

fn seconds_from(variable: &str, default: u64) -> u64 {
    std::env::var(variable)
        .ok()
        .and_then(|text| text.parse().ok())
        .unwrap_or(default)
}

/// How long the six agents run (`FLEET_SCALE_SECONDS`, default 60).
fn seconds() -> u64 {
    seconds_from("FLEET_SCALE_SECONDS", 60)
}

/// How long the one agent alone runs first (`FLEET_SCALE_ALONE_SECONDS`, default the same as the six):
/// its missed-cycle count is the baseline, which does not need the whole ten minutes.
fn alone_seconds() -> u64 {
    seconds_from("FLEET_SCALE_ALONE_SECONDS", seconds())
}

fn cpu_seconds() -> f64 {
    // utime and stime, fields 14 and 15 of /proc/self/stat, in clock ticks (100 Hz on Linux).
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit_once(')').map(|(_, rest)| rest).unwrap_or_default();
    let fields: Vec<&str> = after.split_whitespace().collect();
    let ticks = |index: usize| {
        fields
            .get(index)
            .and_then(|f| f.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    (ticks(11) + ticks(12)) / 100.0
}

fn rss_mb() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .unwrap_or_default()
        .lines()
        .find_map(|line| line.strip_prefix("VmRSS:"))
        .and_then(|rest| rest.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(0.0, |kb| kb / 1024.0)
}

fn status_value(path: &Path, key: &str) -> u64 {
    std::fs::read_to_string(path)
        .unwrap_or_default()
        .lines()
        .find_map(|line| line.strip_prefix(key)?.trim().parse().ok())
        .unwrap_or(0)
}

struct Agents {
    processes: Vec<link_support::AgentProcess>,
    status: Vec<PathBuf>,
    fingerprints: Vec<link::Fingerprint>,
    inventory: Inventory,
}

fn start_agents(count: usize, station: &Identity, tag: &str) -> Agents {
    let mut processes = Vec::new();
    let mut status = Vec::new();
    let mut fingerprints = Vec::new();
    let mut text = String::new();
    for index in 0..count {
        let directory = link_support::scratch_directory(&format!("fleet-scale-{tag}-{index}"));
        let agent = Identity::load_or_generate(&directory, Role::Agent).expect("agent identity");
        TrustStore::with([station.fingerprint()])
            .save(&directory, Role::Station)
            .expect("trust");
        let status_file = directory.join("status");
        let status_text = status_file.display().to_string();
        let seed = (index + 1).to_string();
        let process = link_support::spawn_agent(
            &[
                "--body",
                "sim",
                "--no-pushes",
                // Six servoed-arm simulators would need both cores of a 2-core machine by themselves.
                "--rigid-arms",
                "--seed",
                &seed,
                "--status-file",
                &status_text,
            ],
            &directory,
        );
        text.push_str(&format!(
            "[[robot]]\nname = \"nao-{index}\"\nhost = \"127.0.0.1\"\nagent_port = {}\n",
            process.address.port()
        ));
        fingerprints.push(agent.fingerprint());
        status.push(status_file);
        processes.push(process);
    }
    Agents {
        processes,
        status,
        fingerprints,
        inventory: Inventory::parse(&text, Path::new("robots.toml")).expect("inventory"),
    }
}

fn percentile(values: &mut [f64], p: f64) -> f64 {
    values.sort_by(f64::total_cmp);
    let rank = ((values.len() as f64 - 1.0) * p).round() as usize;
    values.get(rank).copied().unwrap_or(f64::NAN)
}

/// What one run measured.
struct Figures {
    /// Each agent's missed cycles and frames answered during the run.
    per_agent: Vec<(u64, u64)>,
    /// Heartbeat RTT p99 to each agent, ms.
    rtt_p99: Vec<f64>,
    /// Key-to-latched time of every robot in every stop, ms.
    latencies: Vec<f64>,
    /// Frame rate from each agent at the end, Hz.
    rates: Vec<f64>,
    /// This process's CPU, % of one core.
    cpu: f64,
    /// This process's RSS at the end, MB.
    rss: f64,
}

/// Run `count` agents for `duration`, with a fleet stop every 5 s when `stops`.
fn run(count: usize, duration: Duration, stops: bool) -> Figures {
    let station = Identity::generate(Role::Station).expect("station");
    let agents = start_agents(count, &station, &count.to_string());
    let mut fleet = Fleet::connect(
        &agents.inventory.robots,
        &station,
        &TrustStore::with(agents.fingerprints.clone()),
    )
    .expect("fleet");
    let mut board = fleet.board();
    let up = link_support::wait_until(Duration::from_secs(20), || {
        fleet.tick(None);
        fleet.sample(&mut board, None);
        std::thread::sleep(Duration::from_millis(100));
        board
            .rows
            .iter()
            .all(|row| row.link == LinkCell::Up && row.arm.is_some())
    });
    assert!(up, "{:?}", board.rows);
    let start_missed: Vec<u64> = agents
        .status
        .iter()
        .map(|p| status_value(p, "missed_cycles"))
        .collect();
    let start_frames: Vec<u64> = agents
        .status
        .iter()
        .map(|p| status_value(p, "frames_answered"))
        .collect();
    let cpu_start = cpu_seconds();
    let started = Instant::now();
    let mut next_stop = started + Duration::from_secs(2);
    let mut latencies = Vec::new();
    let mut rates = Vec::new();
    while started.elapsed() < duration {
        fleet.tick(None);
        fleet.sample(&mut board, None);
        if stops && Instant::now() >= next_stop {
            for robot in fleet.robots() {
                let _ = robot.link.command(Command::Arm);
            }
            fleet.stop_all();
            let settled = link_support::wait_until(Duration::from_secs(3), || {
                fleet
                    .stop_states()
                    .iter()
                    .all(|s| !matches!(s, StopCell::Sent | StopCell::Idle))
            });
            assert!(settled, "{:?}", fleet.stop_states());
            for stop in fleet.stop_states() {
                assert!(
                    matches!(stop, StopCell::Latched { .. }),
                    "a robot did not latch: {stop:?}"
                );
                if let StopCell::Latched { after_ms } = stop {
                    latencies.push(after_ms as f64);
                }
            }
            for robot in fleet.robots() {
                let _ = robot.link.command(Command::Disarm);
            }
            next_stop += Duration::from_secs(5);
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let wall = started.elapsed().as_secs_f64();
    let cpu = (cpu_seconds() - cpu_start) / wall * 100.0;
    let rss = rss_mb();
    let mut rtt_p99 = Vec::new();
    for robot in fleet.robots() {
        let statistics = robot.link.statistics();
        rtt_p99.push(
            statistics
                .health
                .round_trip
                .map_or(f64::NAN, |trip| trip.p99.as_secs_f64() * 1000.0),
        );
        rates.push(statistics.health.frame_rate_hz);
    }
    // Let the status files catch up (written every second).
    std::thread::sleep(Duration::from_millis(1100));
    let per_agent = agents
        .status
        .iter()
        .enumerate()
        .map(|(i, p)| {
            (
                status_value(p, "missed_cycles") - start_missed[i],
                status_value(p, "frames_answered") - start_frames[i],
            )
        })
        .collect();
    // A frame as it goes on the wire: one version byte and the postcard body.
    if let Some(frame) = fleet.robots().first().and_then(|robot| robot.link.latest_frame()) {
        let mut bytes = Vec::new();
        protocol::wire::encode(&AgentDatagram::Sensors(frame), &mut bytes).expect("encode");
        eprintln!("encoded sensor datagram: {} bytes", bytes.len());
    }
    drop(agents.processes);
    Figures {
        per_agent,
        rtt_p99,
        latencies,
        rates,
        cpu,
        rss,
    }
}

#[test]
#[ignore = "an experiment of minutes; docs/experiments/fleet-scale.md"]
fn six_agents_on_simulated_bodies() {
    let duration = Duration::from_secs(seconds());
    let alone = run(1, Duration::from_secs(alone_seconds()), false);
    eprintln!(
        "one agent alone for {} s: (missed, frames) {:?}, RTT p99 {:.2?} ms, station CPU {:.1} %, RSS {:.1} MB",
        alone_seconds(),
        alone.per_agent,
        alone.rtt_p99,
        alone.cpu,
        alone.rss
    );
    let mut six = run(6, duration, true);
    eprintln!(
        "six agents for {} s: (missed, frames) {:?}",
        duration.as_secs(),
        six.per_agent
    );
    eprintln!("RTT p99 per agent, ms: {:.2?}", six.rtt_p99);
    eprintln!("frame rate per agent, Hz: {:.1?}", six.rates);
    let stops = six.latencies.len();
    let p50 = percentile(&mut six.latencies, 0.5);
    let p99 = percentile(&mut six.latencies, 0.99);
    let max = six.latencies.last().copied().unwrap_or(f64::NAN);
    eprintln!(
        "fleet stop, key to latched frame, {stops} robot-stops: p50 {p50:.0} ms, p99 {p99:.0} ms, max {max:.0} ms"
    );
    eprintln!(
        "station (this process): CPU {:.1} % of one core, RSS {:.1} MB",
        six.cpu, six.rss
    );
    assert_eq!(six.per_agent.len(), 6);
}
