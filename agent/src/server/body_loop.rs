//! The body loop: one OS thread that reads the body, runs the executor, writes the body and publishes the
//! frame, every cycle, whatever the network or the body does. It never awaits anything: the network reaches
//! the executor through a mutex held for microseconds, and frames leave through a watch channel.
//!
//! The executor (and with it the watchdog) runs on every pass, also when the body has nothing new: LoLA
//! silent for a cycle, a frame that could not be read, a socket that is gone. Every frame LoLA sends is
//! answered, an unreadable one with the last good sensors. If the executor's lock is ever poisoned (a
//! network thread panicked while holding it), the loop stops trusting the executor and sits the robot down
//! itself, then relaxes it: the failsafe, never skipped cycles.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use protocol::lola::Leds;
use protocol::{Actuation, AgentEvent, BodySensors, Joints, SensorFrame};
use tokio::sync::{broadcast, watch};

use crate::body::lola::SharedLolaCounters;
use crate::body::{Body, BodyError, Pacing};
use crate::log::{self, FAULT_LOG_INTERVAL, Throttle};
use robot::executor::Executor;
use robot::executor::poses::{PoseTransition, active_stiffness, sit_pose};

/// A LoLA fault is reported at most this often, so a dead socket cannot flood the station.
const FAULT_REPORT_INTERVAL: Duration = Duration::from_secs(1);

/// A body that delivered no sensors for longer than this may have gone limp or been moved: the executor
/// ramps from the measured pose again (five LoLA cycles).
const RESUME_GAP: Duration = Duration::from_millis(60);

/// How long the loop's own failsafe takes to sit the robot down before relaxing it.
const FAILSAFE_SIT: Duration = Duration::from_millis(1500);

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
    /// Body read or write errors (silent cycles not included).
    pub body_errors: AtomicU64,
    /// Frames that arrived but could not be read, each answered with the last good sensors.
    pub unreadable_frames: AtomicU64,
    /// Passes on which the body had nothing new and the executor ran on its timer.
    pub silent_cycles: AtomicU64,
    /// Longest time spent in one cycle's work, ns.
    pub longest_cycle_ns: AtomicU64,
    /// Longest wait for the executor's lock (held by a network thread) within one cycle, ns: the part of
    /// a long cycle that is contention rather than work.
    pub longest_executor_wait_ns: AtomicU64,
    /// Longest time the loop woke after the deadline it slept to, ns (clocked bodies): the part of a
    /// miss that is the operating system's, not the agent's.
    pub longest_oversleep_ns: AtomicU64,
    /// The LoLA body's own counters, stored every pass (zero for other bodies).
    pub lola: SharedLolaCounters,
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

/// The loop's own way down when the executor can no longer be trusted.
#[derive(Debug, Clone, Copy)]
struct Failsafe {
    sit: PoseTransition,
}

impl Failsafe {
    fn begin(now: Duration, last: &Actuation) -> Self {
        Failsafe {
            sit: PoseTransition {
                from: last.position,
                to: sit_pose(),
                started: now,
                duration: FAILSAFE_SIT,
            },
        }
    }

    fn actuation(&self, now: Duration) -> Actuation {
        let done = self.sit.progress(now) >= 1.0;
        Actuation {
            position: self.sit.at(now),
            stiffness: if done {
                Joints::splat(0.0)
            } else {
                active_stiffness()
            },
        }
    }
}

/// What the body gave on one pass.
enum Pass {
    /// New sensors: answer them.
    Fresh,
    /// A frame came that could not be read: answer it with the last good sensors.
    Unreadable,
    /// Nothing to answer: run the executor for its timers only.
    Quiet,
}

/// Run the loop on the current thread until `shared.stop` is set.
pub fn run(mut body: Box<dyn Body>, shared: LoopShared) {
    let mut last_sensors = BodySensors::default();
    let mut have_sensors = false;
    let mut last_sensors_at: Option<Instant> = None;
    let mut last_fault_report: Option<Instant> = None;
    let mut fault_log = Throttle::new(FAULT_LOG_INTERVAL);
    let mut deadline = Instant::now();
    let mut body_missed_before = 0u64;
    let mut last_actuation: Option<Actuation> = None;
    let mut failsafe: Option<Failsafe> = None;
    let clocked = matches!(body.pacing(), Pacing::Clocked(_));
    log::line(format_args!("body loop started on the {} body", body.name()));
    while !shared.stop.load(Ordering::Relaxed) {
        let read = body.read();
        let work_started = Instant::now();
        if body.take_connection_news() {
            log::line(format_args!("{}: connected", body.name()));
        }
        let pass = match read {
            Ok(sensors) => {
                let resumed = last_sensors_at.is_some_and(|at| at.elapsed() > RESUME_GAP);
                last_sensors = sensors;
                have_sensors = true;
                last_sensors_at = Some(Instant::now());
                if resumed && let Ok(mut executor) = shared.executor.lock() {
                    executor.resume_from_measured();
                }
                if shared.identity.get().is_none()
                    && let Some(identity) = body.identity()
                {
                    let _ = shared.identity.set(identity);
                }
                Pass::Fresh
            }
            Err(BodyError::Silent) => {
                shared.counters.silent_cycles.fetch_add(1, Ordering::Relaxed);
                Pass::Quiet
            }
            Err(error) => {
                let unreadable = matches!(error, BodyError::Unreadable(_));
                if unreadable {
                    shared.counters.unreadable_frames.fetch_add(1, Ordering::Relaxed);
                } else {
                    shared.counters.body_errors.fetch_add(1, Ordering::Relaxed);
                }
                report_fault(&shared, &mut last_fault_report, &mut fault_log, &error);
                if unreadable || (clocked && have_sensors) {
                    Pass::Unreadable
                } else {
                    Pass::Quiet
                }
            }
        };
        let now = shared.start.elapsed();
        let (actuation, leds) = match failsafe {
            Some(failsafe) => (failsafe.actuation(now), failsafe_leds()),
            None => match cycle_executor(&shared, now, &last_sensors) {
                Some(answer) => answer,
                None => {
                    log::line(format_args!(
                        "internal error: the executor's lock is poisoned; sitting down and relaxing. \
                         Restart the agent."
                    ));
                    let from = last_actuation.unwrap_or(Actuation {
                        position: last_sensors.position,
                        stiffness: Joints::splat(0.0),
                    });
                    let started = Failsafe::begin(now, &from);
                    failsafe = Some(started);
                    (started.actuation(now), failsafe_leds())
                }
            },
        };
        if matches!(pass, Pass::Fresh | Pass::Unreadable) {
            last_actuation = Some(actuation);
            if let Err(error) = body.write(&actuation, &leds) {
                shared.counters.body_errors.fetch_add(1, Ordering::Relaxed);
                report_fault(&shared, &mut last_fault_report, &mut fault_log, &error);
            }
            shared.counters.cycles.fetch_add(1, Ordering::Relaxed);
        }
        if let Some(lola) = body.lola_counters() {
            shared.counters.lola.store(&lola);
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
            pace(&shared.counters, &mut deadline, period);
        }
    }
}

/// One executor cycle: the actuation and LEDs to write, after publishing the frame and events. `None` if the
/// executor's lock is poisoned.
fn cycle_executor(shared: &LoopShared, now: Duration, sensors: &BodySensors) -> Option<(Actuation, Leds)> {
    let waiting_since = Instant::now();
    let executor = shared.executor.lock();
    let waited = u64::try_from(waiting_since.elapsed().as_nanos()).unwrap_or(u64::MAX);
    shared
        .counters
        .longest_executor_wait_ns
        .fetch_max(waited, Ordering::Relaxed);
    let output = executor.ok()?.cycle(now, sensors);
    shared.frames.send_replace(Some(output.frame));
    for event in output.events {
        log::executor_event(&event);
        let _ = shared.events.send(event);
    }
    Some((output.actuation, output.leds))
}

/// The chest red and everything else dark: the agent needs a restart.
fn failsafe_leds() -> Leds {
    let mut leds = Leds::default();
    leds.chest.red = 1.0;
    leds
}

fn report_fault(
    shared: &LoopShared,
    last_report: &mut Option<Instant>,
    throttle: &mut Throttle,
    error: &BodyError,
) {
    let now = Instant::now();
    if let Some(held_back) = throttle.ready(now) {
        if held_back > 0 {
            log::line(format_args!(
                "{error} (and {held_back} more body faults in the last second)"
            ));
        } else {
            log::line(format_args!("{error}"));
        }
    }
    if last_report.is_none_or(|at| at.elapsed() >= FAULT_REPORT_INTERVAL) {
        *last_report = Some(now);
        let _ = shared.events.send(AgentEvent::LolaFault(error.to_string()));
    }
}

/// Sleep to the next deadline of a clocked body, counting late and missed cycles.
fn pace(counters: &LoopCounters, deadline: &mut Instant, period: Duration) {
    *deadline += period;
    let now = Instant::now();
    if now > *deadline {
        let behind = now - *deadline;
        let skipped = (behind.as_nanos() / period.as_nanos().max(1)) as u64;
        if skipped > 0 {
            counters.missed_cycles.fetch_add(skipped, Ordering::Relaxed);
            *deadline = now;
        } else {
            counters.late_cycles.fetch_add(1, Ordering::Relaxed);
        }
    } else {
        std::thread::sleep(*deadline - now);
        let overslept =
            u64::try_from(Instant::now().saturating_duration_since(*deadline).as_nanos()).unwrap_or(u64::MAX);
        counters
            .longest_oversleep_ns
            .fetch_max(overslept, Ordering::Relaxed);
    }
}
