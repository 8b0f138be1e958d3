//! The body loop: one OS thread that reads the body, runs the executor, writes the body and publishes the
//! frame, every cycle, whatever the network does. It never awaits anything: the network reaches the
//! executor through a mutex held for microseconds, and frames leave through a watch channel.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use protocol::{AgentEvent, BodySensors, SensorFrame};
use tokio::sync::{broadcast, watch};

use crate::body::{Body, Pacing};
use crate::executor::Executor;

/// A LoLA fault is reported at most this often, so a dead socket cannot flood the station.
const FAULT_REPORT_INTERVAL: Duration = Duration::from_secs(1);

/// Counters the body loop keeps, shared with whoever wants to read them.
#[derive(Debug, Default)]
pub struct LoopCounters {
    /// Cycles completed.
    pub cycles: AtomicU64,
    /// Whole cycles skipped because the loop fell behind (clocked bodies) or frames the body had to drop
    /// because the agent answered too late (LoLA).
    pub missed_cycles: AtomicU64,
    /// Cycles that finished after their deadline but within the next cycle.
    pub late_cycles: AtomicU64,
    /// Body read or write errors.
    pub body_errors: AtomicU64,
    /// Longest time spent in one cycle's work, ns.
    pub longest_cycle_ns: AtomicU64,
    /// Longest wait for the executor's lock (held by a network thread) within one cycle, ns: the part of
    /// a long cycle that is contention rather than work.
    pub longest_executor_wait_ns: AtomicU64,
    /// Longest time the loop woke after the deadline it slept to, ns (clocked bodies): the part of a
    /// miss that is the operating system's, not the agent's.
    pub longest_oversleep_ns: AtomicU64,
}

/// The channels and shared state the loop talks through.
#[derive(Debug, Clone)]
pub struct LoopShared {
    /// The executor, shared with the network.
    pub executor: Arc<Mutex<Executor>>,
    /// The robot clock's origin, shared with the network.
    pub start: Instant,
    /// The newest frame.
    pub frames: watch::Sender<Option<SensorFrame>>,
    /// Agent events.
    pub events: broadcast::Sender<AgentEvent>,
    /// Counters.
    pub counters: Arc<LoopCounters>,
    /// Set to stop the loop.
    pub stop: Arc<AtomicBool>,
    /// Which robot the body is, set once it says so.
    pub identity: Arc<OnceLock<protocol::RobotIdentity>>,
}

/// Run the loop on the current thread until `shared.stop` is set.
pub fn run(mut body: Box<dyn Body>, shared: LoopShared) {
    let mut last_sensors = BodySensors::default();
    let mut have_sensors = false;
    let mut last_fault_report: Option<Instant> = None;
    let mut deadline = Instant::now();
    let mut body_missed_before = 0u64;
    while !shared.stop.load(Ordering::Relaxed) {
        let read = body.read();
        let work_started = Instant::now();
        // A self-paced body (LoLA) with no message has nothing to answer; a clocked one answers with the
        // last sensors it had.
        let clocked = matches!(body.pacing(), Pacing::Clocked(_));
        let answer = match read {
            Ok(sensors) => {
                last_sensors = sensors;
                have_sensors = true;
                if shared.identity.get().is_none()
                    && let Some(identity) = body.identity()
                {
                    let _ = shared.identity.set(identity);
                }
                true
            }
            Err(error) => {
                shared.counters.body_errors.fetch_add(1, Ordering::Relaxed);
                if last_fault_report.is_none_or(|at| at.elapsed() >= FAULT_REPORT_INTERVAL) {
                    last_fault_report = Some(Instant::now());
                    let _ = shared.events.send(AgentEvent::LolaFault(error.to_string()));
                }
                clocked && have_sensors
            }
        };
        if answer {
            let now = shared.start.elapsed();
            let waiting_since = Instant::now();
            let executor = shared.executor.lock();
            let waited = u64::try_from(waiting_since.elapsed().as_nanos()).unwrap_or(u64::MAX);
            shared
                .counters
                .longest_executor_wait_ns
                .fetch_max(waited, Ordering::Relaxed);
            let output = match executor {
                Ok(mut executor) => Some(executor.cycle(now, &last_sensors)),
                Err(_) => None,
            };
            if let Some(output) = output {
                if let Err(error) = body.write(&output.actuation) {
                    shared.counters.body_errors.fetch_add(1, Ordering::Relaxed);
                    if last_fault_report.is_none_or(|at| at.elapsed() >= FAULT_REPORT_INTERVAL) {
                        last_fault_report = Some(Instant::now());
                        let _ = shared.events.send(AgentEvent::LolaFault(error.to_string()));
                    }
                }
                shared.frames.send_replace(Some(output.frame));
                for event in output.events {
                    let _ = shared.events.send(event);
                }
                shared.counters.cycles.fetch_add(1, Ordering::Relaxed);
            }
        }
        let work = u64::try_from(work_started.elapsed().as_nanos()).unwrap_or(u64::MAX);
        shared
            .counters
            .longest_cycle_ns
            .fetch_max(work, Ordering::Relaxed);
        let body_missed = body.missed_cycles();
        shared
            .counters
            .missed_cycles
            .fetch_add(body_missed.saturating_sub(body_missed_before), Ordering::Relaxed);
        body_missed_before = body_missed;
        if let Pacing::Clocked(period) = body.pacing() {
            deadline += period;
            let now = Instant::now();
            if now > deadline {
                let behind = now - deadline;
                let skipped = (behind.as_nanos() / period.as_nanos().max(1)) as u64;
                if skipped > 0 {
                    shared
                        .counters
                        .missed_cycles
                        .fetch_add(skipped, Ordering::Relaxed);
                    deadline = now;
                } else {
                    shared.counters.late_cycles.fetch_add(1, Ordering::Relaxed);
                }
            } else {
                std::thread::sleep(deadline - now);
                let overslept = u64::try_from(Instant::now().saturating_duration_since(deadline).as_nanos())
                    .unwrap_or(u64::MAX);
                shared
                    .counters
                    .longest_oversleep_ns
                    .fetch_max(overslept, Ordering::Relaxed);
            }
        }
    }
}
