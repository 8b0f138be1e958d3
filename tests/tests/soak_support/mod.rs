//! The soak session shared by the short CI soak (`tests/tests/soak.rs`) and the long soak command
//! (`tests/examples/soak.rs`): a real-time loopback session (in-process agent on the stand-in body, a
//! paired station over QUIC on 127.0.0.1) that walks, keeps the walk alive with corrections at 20 Hz and
//! sends a reliable command every second, while it samples the process's resident memory
//! (`VmRSS` in /proc/self/status), counts panics in any thread, and reads the agent's cycle counters and
//! the station's round-trip statistics.
#![allow(dead_code)]

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use agent::body::stand_in::StandInBody;
use agent::server::{AgentSettings, RunningAgent};
use link::{BlockingStationLink, ClientSettings, ControlState, Identity, Role, TrustStore};
use protocol::{
    Command, GaitTag, Hello, HipCorrection, PROTOCOL_VERSION, Reply, StationDatagram, WalkProgram,
    schema_hash,
};
use robot::executor::ExecutorConfig;

/// What a soak run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct SoakReport {
    /// How long the session ran.
    pub duration: Duration,
    /// Panics in any thread of the process during the run.
    pub panics: u64,
    /// Resident memory after the warm-up, KiB.
    pub rss_after_warmup_kib: u64,
    /// Resident memory at the end, KiB.
    pub rss_at_end_kib: u64,
    /// Highest resident memory seen after the warm-up, KiB.
    pub rss_peak_kib: u64,
    /// Agent body cycles completed.
    pub cycles: u64,
    /// Agent body cycles missed.
    pub missed_cycles: u64,
    /// Agent cycles that finished late but within the next cycle.
    pub late_cycles: u64,
    /// Longest single cycle of agent work.
    pub longest_cycle: Duration,
    /// Heartbeat round trip p50 and p99 over the link's recent window (the last 2048 echoes).
    pub round_trip_p50: Duration,
    /// See `round_trip_p50`.
    pub round_trip_p99: Duration,
    /// The worst windowed p99 seen during the run (sampled once a second).
    pub worst_round_trip_p99: Duration,
    /// Reliable commands sent, and their latency p99 and maximum.
    pub commands: u64,
    /// Commands that did not get an Ack.
    pub failed_commands: u64,
    /// p99 of the command latencies.
    pub command_p99: Duration,
    /// Longest command latency.
    pub command_max: Duration,
    /// The first command that did not get an Ack, and what it got instead.
    pub first_failure: Option<String>,
    /// The agent's state at the end (a watchdog fallback shows here).
    pub final_state: protocol::AgentState,
    /// Sensor frames the station received.
    pub frames_received: u64,
    /// Connections the agent accepted (1 means the link never dropped).
    pub connections: u64,
}

impl SoakReport {
    /// Resident-memory growth from the end of the warm-up to the end, percent.
    pub fn rss_growth_percent(&self) -> f64 {
        if self.rss_after_warmup_kib == 0 {
            return f64::NAN;
        }
        (self.rss_at_end_kib as f64 - self.rss_after_warmup_kib as f64) * 100.0
            / self.rss_after_warmup_kib as f64
    }

    /// Missed cycles as a share of all cycles, percent.
    pub fn missed_percent(&self) -> f64 {
        self.missed_cycles as f64 * 100.0 / (self.cycles + self.missed_cycles).max(1) as f64
    }
}

impl std::fmt::Display for SoakReport {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(formatter, "soak over {:.0} s", self.duration.as_secs_f64())?;
        writeln!(formatter, "  panics                {}", self.panics)?;
        writeln!(
            formatter,
            "  RSS                   {} KiB after warm-up, {} KiB at end, peak {} KiB, growth {:+.2} %",
            self.rss_after_warmup_kib,
            self.rss_at_end_kib,
            self.rss_peak_kib,
            self.rss_growth_percent()
        )?;
        writeln!(
            formatter,
            "  agent cycles          {} done, {} missed ({:.3} %), {} late, longest {:?}",
            self.cycles,
            self.missed_cycles,
            self.missed_percent(),
            self.late_cycles,
            self.longest_cycle
        )?;
        writeln!(
            formatter,
            "  heartbeat RTT         p50 {:?}, p99 {:?} (recent window), worst windowed p99 {:?}",
            self.round_trip_p50, self.round_trip_p99, self.worst_round_trip_p99
        )?;
        writeln!(
            formatter,
            "  commands              {} sent, {} failed, latency p99 {:?}, max {:?}",
            self.commands, self.failed_commands, self.command_p99, self.command_max
        )?;
        writeln!(
            formatter,
            "  first failure         {}",
            self.first_failure.as_deref().unwrap_or("none")
        )?;
        writeln!(formatter, "  final agent state     {:?}", self.final_state)?;
        write!(
            formatter,
            "  frames / connections  {} frames, {} connection(s)",
            self.frames_received, self.connections
        )
    }
}

/// Resident memory of this process, KiB, from /proc/self/status (0 where that file does not exist).
pub fn resident_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|status| {
            status
                .lines()
                .find_map(|line| line.strip_prefix("VmRSS:"))
                .and_then(|rest| rest.split_whitespace().next())
                .and_then(|value| value.parse().ok())
        })
        .unwrap_or(0)
}

fn gait() -> WalkProgram {
    WalkProgram::Gait {
        tag: GaitTag::Flat,
        // The paper's Table 2 gait: slow enough that any test machine keeps up.
        parameters: control::gait::parameters::paper_parameters(),
    }
}

/// Count panics in every thread (chained before the default hook, which still prints them).
fn panic_counter() -> Arc<AtomicU64> {
    let counter = Arc::new(AtomicU64::new(0));
    let hook_counter = Arc::clone(&counter);
    let previous = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |information| {
        hook_counter.fetch_add(1, Ordering::Relaxed);
        previous(information);
    }));
    counter
}

/// Run a soak session for `duration` (the first tenth, at least 2 s, is warm-up for the memory baseline).
pub fn run(duration: Duration) -> Result<SoakReport, String> {
    let panics = panic_counter();
    let station_identity = Identity::generate(Role::Station).map_err(|error| error.to_string())?;
    let agent_identity = Identity::generate(Role::Agent).map_err(|error| error.to_string())?;
    let settings = AgentSettings {
        listen: "127.0.0.1:0"
            .parse()
            .map_err(|error| format!("address: {error}"))?,
        identity: agent_identity.clone(),
        trust: TrustStore::with([station_identity.fingerprint()]),
        executor: ExecutorConfig::default(),
    };
    let agent =
        RunningAgent::start(Box::new(StandInBody::new()), settings).map_err(|error| error.to_string())?;
    let hello = Hello {
        protocol_version: PROTOCOL_VERSION,
        schema_hash: schema_hash(),
        software: "soak station".into(),
    };
    let client = ClientSettings::new(
        agent.local_addr(),
        station_identity,
        TrustStore::with([agent_identity.fingerprint()]),
        hello,
    );
    let station = BlockingStationLink::start(client).map_err(|error| error.to_string())?;
    if station.wait_for_handshake(Duration::from_secs(10)) != ControlState::Allowed {
        return Err(format!("no handshake: {:?}", station.statistics()));
    }
    for command in [Command::Arm, Command::SetWalkProgram(gait())] {
        match station.command(command) {
            Ok(Reply::Ack { .. }) => {}
            other => return Err(format!("starting the walk: {other:?}")),
        }
    }
    let started = Instant::now();
    let warmup = (duration / 10).max(Duration::from_secs(2)).min(duration);
    let mut rss_after_warmup = 0;
    let mut rss_peak = 0;
    let mut latencies = Vec::new();
    let mut failed_commands = 0;
    let mut first_failure = None;
    let mut worst_p99 = Duration::ZERO;
    let mut sequence = 0u64;
    let mut next_command = started + Duration::from_secs(1);
    let mut next_sample = started + Duration::from_secs(1);
    while started.elapsed() < duration {
        sequence += 1;
        let correction = StationDatagram::Correction {
            sequence,
            correction: HipCorrection::default(),
            valid_for_ms: 150,
        };
        let _ = station.send_datagram(&correction);
        let now = Instant::now();
        if now >= next_command {
            next_command += Duration::from_secs(1);
            // A gait switch exercises the reliable stream without interrupting the walk.
            let switch = match gait() {
                WalkProgram::Gait { tag, parameters } => Command::SwitchGait { tag, parameters },
                _ => Command::Arm,
            };
            let sent = Instant::now();
            match station.command(switch) {
                Ok(Reply::Ack { .. }) => latencies.push(sent.elapsed()),
                other => {
                    failed_commands += 1;
                    if first_failure.is_none() {
                        first_failure = Some(format!(
                            "at {:.1} s: {other:?} (agent {:?})",
                            started.elapsed().as_secs_f64(),
                            agent.state()
                        ));
                    }
                }
            }
        }
        if now >= next_sample {
            next_sample += Duration::from_secs(1);
            let rss = resident_kib();
            if started.elapsed() >= warmup {
                if rss_after_warmup == 0 {
                    rss_after_warmup = rss;
                }
                rss_peak = rss_peak.max(rss);
            }
            if let Some(round_trip) = station.statistics().health.round_trip {
                worst_p99 = worst_p99.max(round_trip.p99);
            }
        }
        std::thread::sleep(Duration::from_millis(50));
    }
    let rss_at_end = resident_kib();
    let link = station.statistics();
    let agent_statistics = agent.statistics();
    latencies.sort();
    let index = ((latencies.len() as f64 - 1.0) * 0.99).round().max(0.0) as usize;
    let round_trip = link.health.round_trip.unwrap_or_default();
    let final_state = agent.state();
    drop(station);
    agent.stop();
    Ok(SoakReport {
        duration: started.elapsed(),
        panics: panics.load(Ordering::Relaxed),
        rss_after_warmup_kib: rss_after_warmup,
        rss_at_end_kib: rss_at_end,
        rss_peak_kib: rss_peak.max(rss_at_end),
        cycles: agent_statistics.cycles,
        missed_cycles: agent_statistics.missed_cycles,
        late_cycles: agent_statistics.late_cycles,
        longest_cycle: agent_statistics.longest_cycle,
        round_trip_p50: round_trip.median,
        round_trip_p99: round_trip.p99,
        worst_round_trip_p99: worst_p99.max(round_trip.p99),
        commands: latencies.len() as u64 + failed_commands,
        failed_commands,
        command_p99: latencies.get(index).copied().unwrap_or_default(),
        command_max: latencies.last().copied().unwrap_or_default(),
        first_failure,
        final_state,
        frames_received: link.health.frames_received,
        connections: agent_statistics.connections,
    })
}
