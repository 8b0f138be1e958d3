//! The agent's server side: it starts the body loop on its own thread and the QUIC listener on a small
//! tokio runtime, and hands each authenticated station connection to [`connection::serve`]. One station
//! at a time controls the robot; the others are read-only until one takes over ([`control`]).

pub mod body_loop;
pub mod connection;
pub mod control;
pub mod realtime;

use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use link::{AgentListener, DropCounts, Identity, LinkError, TrustStore};
use protocol::AgentState;
use tokio::sync::{broadcast, watch};

use crate::body::Body;
use body_loop::{LoopCounters, LoopShared};
use connection::ConnectionContext;
pub use realtime::BodyScheduling;
use robot::executor::{Executor, ExecutorConfig, ExecutorCounters};

/// How to start an agent.
#[derive(Debug, Clone)]
pub struct AgentSettings {
    /// Where to listen (port 0 picks one).
    pub listen: SocketAddr,
    /// The agent's identity.
    pub identity: Identity,
    /// The stations it trusts.
    pub trust: TrustStore,
    /// Executor tuning.
    pub executor: ExecutorConfig,
}

/// Why the agent could not start.
#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    /// The link could not be set up.
    #[error(transparent)]
    Link(#[from] LinkError),
    /// A thread or runtime could not be started.
    #[error("starting {what}: {source}")]
    Start {
        /// The thread or runtime.
        what: &'static str,
        /// The cause.
        source: std::io::Error,
    },
}

/// A snapshot of what the agent has done.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AgentStatistics {
    /// Body cycles completed.
    pub cycles: u64,
    /// Body cycles missed (see [`LoopCounters::missed_cycles`]).
    pub missed_cycles: u64,
    /// Cycles that finished after their deadline.
    pub late_cycles: u64,
    /// Body read or write errors.
    pub body_errors: u64,
    /// Frames that arrived but could not be decoded (each answered with the last good sensors).
    pub unreadable_frames: u64,
    /// Passes on which the body had nothing new and the executor ran on its timer.
    pub silent_cycles: u64,
    /// The LoLA stream's counters (zero for other bodies).
    pub lola: crate::body::lola::LolaCounters,
    /// Longest single cycle of work.
    pub longest_cycle: Duration,
    /// Longest wait for the executor's lock in one cycle (contention with the network threads).
    pub longest_executor_wait: Duration,
    /// Longest wake-up after a cycle's deadline (the operating system's share of a late cycle).
    pub longest_oversleep: Duration,
    /// Bad input dropped on the link (unauthenticated peers included).
    pub link_drops: DropCounts,
    /// Input dropped by the executor.
    pub executor: ExecutorCounters,
    /// Connections accepted.
    pub connections: u64,
}

/// A running agent: body loop thread plus network runtime. Dropping it stops both.
pub struct RunningAgent {
    local_addr: SocketAddr,
    runtime: Option<tokio::runtime::Runtime>,
    body_thread: Option<std::thread::JoinHandle<()>>,
    stop: Arc<AtomicBool>,
    counters: Arc<LoopCounters>,
    executor: Arc<Mutex<Executor>>,
    link_counters: Arc<link::DropCounters>,
    connections: Arc<std::sync::atomic::AtomicU64>,
    frames: watch::Receiver<Option<protocol::SensorFrame>>,
    scheduling: Arc<OnceLock<BodyScheduling>>,
    listener: AgentListener,
    start: Instant,
}

impl std::fmt::Debug for RunningAgent {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter
            .debug_struct("RunningAgent")
            .field("local_addr", &self.local_addr)
            .finish()
    }
}

impl RunningAgent {
    /// Start the body loop on `body` and listen for stations.
    pub fn start(body: Box<dyn Body>, settings: AgentSettings) -> Result<Self, AgentError> {
        let runtime = tokio::runtime::Builder::new_multi_thread()
            .worker_threads(2)
            .thread_name("agent-network")
            // Refused without the privilege, like the body thread's; then they simply stay normal.
            .on_thread_start(|| {
                let _ = realtime::promote_current_thread_to(realtime::NETWORK_THREAD_PRIORITY);
            })
            .enable_all()
            .build()
            .map_err(|source| AgentError::Start {
                what: "network runtime",
                source,
            })?;
        let listener = {
            let _guard = runtime.enter();
            AgentListener::bind(settings.listen, &settings.identity, settings.trust.clone())?
        };
        let local_addr = listener.local_addr()?;
        let link_counters = listener.counters();
        let executor = Arc::new(Mutex::new(Executor::new(settings.executor)));
        let (frames, frame_receiver) = watch::channel(None);
        let (events, _) = broadcast::channel(256);
        let stop = Arc::new(AtomicBool::new(false));
        let counters = Arc::new(LoopCounters::default());
        let start = Instant::now();
        let identity = Arc::new(OnceLock::new());
        let shared = LoopShared {
            identity: Arc::clone(&identity),
            executor: Arc::clone(&executor),
            start,
            frames,
            events: events.clone(),
            counters: Arc::clone(&counters),
            stop: Arc::clone(&stop),
        };
        let scheduling = Arc::new(OnceLock::new());
        let body_thread = std::thread::Builder::new()
            .name("agent-body".into())
            .spawn({
                let scheduling = Arc::clone(&scheduling);
                move || {
                    let _ = scheduling.set(realtime::promote_current_thread());
                    body_loop::run(body, shared)
                }
            })
            .map_err(|source| AgentError::Start {
                what: "body thread",
                source,
            })?;
        let context = ConnectionContext {
            executor: Arc::clone(&executor),
            start,
            frames: frame_receiver.clone(),
            events,
            counters: Arc::clone(&link_counters),
            identity,
            registry: Arc::new(Mutex::new(control::Registry::default())),
        };
        let connections = Arc::new(std::sync::atomic::AtomicU64::new(0));
        runtime.spawn(accept_loop(listener.clone(), context, Arc::clone(&connections)));
        Ok(RunningAgent {
            local_addr,
            runtime: Some(runtime),
            body_thread: Some(body_thread),
            stop,
            counters,
            executor,
            link_counters,
            connections,
            frames: frame_receiver,
            scheduling,
            listener,
            start,
        })
    }

    /// Begin a controlled stop: the robot sits down and relaxes (see [`Executor::begin_shutdown`]).
    pub fn begin_shutdown(&self) {
        let now = self.start.elapsed();
        if let Ok(mut executor) = self.executor.lock() {
            executor.begin_shutdown(now);
        }
    }

    /// Whether the robot is seated and relaxed after [`RunningAgent::begin_shutdown`] (a poisoned executor
    /// counts as done: the body loop's own failsafe has taken over).
    pub fn shutdown_complete(&self) -> bool {
        self.executor
            .lock()
            .map(|executor| executor.shutdown_complete())
            .unwrap_or(true)
    }

    /// Relax at once (see [`Executor::relax_now`]).
    pub fn relax_now(&self) {
        if let Ok(mut executor) = self.executor.lock() {
            executor.relax_now();
        }
    }

    /// Close every station connection with the reason "agent stopping" and accept no more.
    pub fn close_link(&self) {
        if let Some(runtime) = &self.runtime {
            let _guard = runtime.enter();
            self.listener.close();
        }
    }

    /// The address the agent listens on.
    pub fn local_addr(&self) -> SocketAddr {
        self.local_addr
    }

    /// The agent state in the newest frame.
    pub fn state(&self) -> AgentState {
        self.executor
            .lock()
            .map(|executor| executor.state())
            .unwrap_or_default()
    }

    /// The newest frame the body loop produced.
    pub fn latest_frame(&self) -> Option<protocol::SensorFrame> {
        *self.frames.borrow()
    }

    /// How the body thread is scheduled (`None` until the thread has started).
    pub fn body_scheduling(&self) -> Option<BodyScheduling> {
        self.scheduling.get().cloned()
    }

    /// A statistics snapshot.
    pub fn statistics(&self) -> AgentStatistics {
        let load = |counter: &std::sync::atomic::AtomicU64| counter.load(Ordering::Relaxed);
        AgentStatistics {
            cycles: load(&self.counters.cycles),
            missed_cycles: load(&self.counters.missed_cycles),
            late_cycles: load(&self.counters.late_cycles),
            body_errors: load(&self.counters.body_errors),
            unreadable_frames: load(&self.counters.unreadable_frames),
            silent_cycles: load(&self.counters.silent_cycles),
            lola: self.counters.lola.load(),
            longest_cycle: Duration::from_nanos(load(&self.counters.longest_cycle_ns)),
            longest_executor_wait: Duration::from_nanos(load(&self.counters.longest_executor_wait_ns)),
            longest_oversleep: Duration::from_nanos(load(&self.counters.longest_oversleep_ns)),
            link_drops: self.link_counters.snapshot(),
            executor: self
                .executor
                .lock()
                .map(|executor| executor.counters())
                .unwrap_or_default(),
            connections: load(&self.connections),
        }
    }

    /// Stop the body loop and the network.
    pub fn stop(mut self) {
        self.shutdown();
    }

    fn shutdown(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.body_thread.take() {
            let _ = thread.join();
        }
        if let Some(runtime) = self.runtime.take() {
            runtime.shutdown_timeout(Duration::from_millis(200));
        }
    }
}

impl Drop for RunningAgent {
    fn drop(&mut self) {
        self.shutdown();
    }
}

async fn accept_loop(
    listener: AgentListener,
    context: ConnectionContext,
    connections: Arc<std::sync::atomic::AtomicU64>,
) {
    while let Some(attempt) = listener.accept().await {
        match attempt {
            Ok(connection) => {
                connections.fetch_add(1, Ordering::Relaxed);
                let station = connection
                    .peer
                    .as_ref()
                    .map_or_else(|| "unknown".to_owned(), ToString::to_string);
                crate::log::line(format_args!(
                    "station {station} connected from {}",
                    connection.connection.remote_address()
                ));
                tokio::spawn(connection::serve(connection, context.clone()));
            }
            // Refused peers are counted by the verifier; the message names the address only.
            Err(error) => crate::log::line(format_args!("refused a connection: {error}")),
        }
    }
}
