//! Loopback bench: an agent on the stand-in body in this process, a station link to it over QUIC on
//! 127.0.0.1 with heartbeats at the body rate (83 Hz), armed and walking with live corrections. Reports
//! the heartbeat round trip (min, p50, p99), frame rate and loss, and the agent's missed body cycles.
//!
//! `cargo bench -p agent --bench loopback` runs 5 s; `cargo bench -p agent --bench loopback -- --seconds 60`
//! is the documented figure; `--seconds 600` is the 10-minute missed-cycle run.

use std::time::{Duration, Instant};

use agent::body::stand_in::StandInBody;
use agent::server::{AgentSettings, RunningAgent};
use link::{BlockingStationLink, ClientSettings, Identity, Role, TrustStore};
use protocol::{
    Command, GaitTag, Hello, HipCorrection, PROTOCOL_VERSION, StationDatagram, WalkProgram, schema_hash,
};
use robot::executor::ExecutorConfig;

fn seconds_argument() -> u64 {
    let arguments: Vec<String> = std::env::args().collect();
    arguments
        .windows(2)
        .find(|pair| pair[0] == "--seconds")
        .and_then(|pair| pair[1].parse().ok())
        .unwrap_or(5)
}

fn gait() -> WalkProgram {
    WalkProgram::Gait {
        tag: GaitTag::Flat,
        // The paper's Table 2 gait: slow enough that any test machine keeps up.
        parameters: control::gait::parameters::paper_parameters(),
    }
}

/// Time the hypervisor took the machine's CPUs away (`steal` in `/proc/stat`, all CPUs), in 10 ms ticks
/// (USER_HZ is 100 on Linux builds for x86 and ARM). `None` where there is no such file.
fn steal_ticks() -> Option<u64> {
    let stat = std::fs::read_to_string("/proc/stat").ok()?;
    let total = stat.lines().next()?;
    // cpu user nice system idle iowait irq softirq steal …
    total.split_whitespace().nth(8)?.parse().ok()
}

/// Missed body cycles set against stolen CPU time, second by second: a miss in a second in which the
/// hypervisor stole time is one the agent could not have prevented.
#[derive(Default)]
struct StealAttribution {
    seconds: u64,
    seconds_with_steal: u64,
    misses_in_seconds_with_steal: u64,
    misses_in_other_seconds: u64,
    steal_ms: u64,
    largest_steal_in_a_second_ms: u64,
}

impl StealAttribution {
    fn add_second(&mut self, misses: u64, steal_ticks: u64) {
        let steal_ms = steal_ticks * 10;
        self.seconds += 1;
        self.steal_ms += steal_ms;
        self.largest_steal_in_a_second_ms = self.largest_steal_in_a_second_ms.max(steal_ms);
        if steal_ms > 0 {
            self.seconds_with_steal += 1;
            self.misses_in_seconds_with_steal += misses;
        } else {
            self.misses_in_other_seconds += misses;
        }
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    if std::env::args().any(|argument| argument == "--list") {
        // `cargo bench -- --list` and `cargo test --benches` probe bench binaries this way.
        println!("loopback: bench");
        return Ok(());
    }
    let seconds = seconds_argument();
    let agent_identity = Identity::generate(Role::Agent)?;
    let station_identity = Identity::generate(Role::Station)?;
    let agent = RunningAgent::start(
        Box::new(StandInBody::new()),
        AgentSettings {
            listen: "127.0.0.1:0".parse()?,
            identity: agent_identity.clone(),
            trust: TrustStore::with([station_identity.fingerprint()]),
            executor: ExecutorConfig::default(),
        },
    )?;
    let hello = Hello {
        protocol_version: PROTOCOL_VERSION,
        schema_hash: schema_hash(),
        software: "bench".into(),
    };
    let mut settings = ClientSettings::new(
        agent.local_addr(),
        station_identity,
        TrustStore::with([agent_identity.fingerprint()]),
        hello,
    );
    settings.heartbeat_interval = Duration::from_millis(12);
    let station = BlockingStationLink::start(settings)?;
    station.wait_for_handshake(Duration::from_secs(5));
    station.command(Command::Arm)?;
    station.command(Command::SetWalkProgram(gait()))?;
    let before = agent.statistics();
    let started = Instant::now();
    let mut sequence = 0;
    let mut attribution = StealAttribution::default();
    let mut second_started = Instant::now();
    let mut second_missed = before.missed_cycles;
    let mut second_steal = steal_ticks();
    while started.elapsed() < Duration::from_secs(seconds) {
        if second_started.elapsed() >= Duration::from_secs(1) {
            let missed = agent.statistics().missed_cycles;
            let steal = steal_ticks();
            if let (Some(now), Some(then)) = (steal, second_steal) {
                attribution.add_second(missed - second_missed, now.saturating_sub(then));
            }
            (second_started, second_missed, second_steal) = (Instant::now(), missed, steal);
        }
        sequence += 1;
        let correction = StationDatagram::Correction {
            sequence,
            correction: HipCorrection::default(),
            valid_for_ms: 150,
        };
        station.send_datagram(&correction)?;
        std::thread::sleep(Duration::from_millis(12));
    }
    let statistics = station.statistics();
    let after = agent.statistics();
    let round_trip = statistics.health.round_trip.ok_or("no heartbeat echoes")?;
    let micros = |duration: Duration| duration.as_secs_f64() * 1e6;
    println!(
        "loopback {seconds} s at 83 Hz: RTT min {:.0} us, p50 {:.0} us, p99 {:.0} us over {} echoes; \
         frames {:.1} Hz, frame loss {:.2} %, heartbeat loss {:.2} %",
        micros(round_trip.minimum),
        micros(round_trip.median),
        micros(round_trip.p99),
        round_trip.samples,
        statistics.health.frame_rate_hz,
        statistics.health.frame_loss_percent,
        statistics.health.heartbeat_loss_percent,
    );
    println!(
        "agent: {} body cycles, {} missed, {} late, longest cycle {:.0} us (longest wait for the executor \
         {:.0} us), latest wake-up {:.0} us after a deadline, link drops {}",
        after.cycles - before.cycles,
        after.missed_cycles - before.missed_cycles,
        after.late_cycles - before.late_cycles,
        micros(after.longest_cycle),
        micros(after.longest_executor_wait),
        micros(after.longest_oversleep),
        statistics.drops.total(),
    );
    if attribution.seconds > 0 {
        println!(
            "steal: {} ms stolen by the hypervisor in {} of {} seconds (most in one second {} ms); missed \
             cycles in those seconds {}, in the others {}",
            attribution.steal_ms,
            attribution.seconds_with_steal,
            attribution.seconds,
            attribution.largest_steal_in_a_second_ms,
            attribution.misses_in_seconds_with_steal,
            attribution.misses_in_other_seconds,
        );
    }
    drop(station);
    agent.stop();
    Ok(())
}
