//! The station's side of the link: connect to a pinned agent, handshake, heartbeat at 10 Hz, keep the
//! latest sensor frame and the health statistics available without blocking, send commands and await
//! their replies, send datagrams, and reconnect with backoff when the connection ends.
//!
//! A version or schema mismatch leaves the link in [`ControlState::TelemetryOnly`]: frames still arrive,
//! but [`StationLink::command`] and corrections are refused here, before anything is sent.

use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use protocol::{
    AgentDatagram, AgentEvent, AgentMessage, Command, CommandEnvelope, ControlNotice, Hello, Reply,
    RobotIdentity, SensorFrame, StationDatagram, StationMessage,
};
use tokio::sync::{broadcast, mpsc, oneshot, watch};

use crate::backoff::Backoff;
use crate::channel::{MessageReader, MessageWriter, receive_datagram, send_datagram};
use crate::counters::{DropCounters, DropCounts};
use crate::error::LinkError;
use crate::failure::LinkFailure;
use crate::health::{HealthSnapshot, LinkHealth};
use crate::identity::Identity;
use crate::transport;
use crate::trust::TrustStore;

/// How the station link is set up.
#[derive(Debug, Clone)]
pub struct ClientSettings {
    /// The agent's address.
    pub agent: SocketAddr,
    /// The station's identity.
    pub identity: Identity,
    /// The agents the station trusts.
    pub trust: TrustStore,
    /// The station's `Hello`.
    pub hello: Hello,
    /// Heartbeat period (10 Hz) when the link sends its own heartbeats.
    pub heartbeat_interval: Duration,
    /// Who sends the heartbeats that keep the agent's watchdog fed.
    pub heartbeats: HeartbeatSource,
    /// How long a command waits for its reply.
    pub command_timeout: Duration,
    /// Reconnection delays.
    pub backoff: Backoff,
    /// Watch only: send no `Hello`, so the agent treats this connection as unauthorised for control and
    /// its heartbeats do not feed the watchdog. For monitors and failsafe tests.
    pub observe_only: bool,
}

impl ClientSettings {
    /// The usual settings for `agent`.
    pub fn new(agent: SocketAddr, identity: Identity, trust: TrustStore, hello: Hello) -> Self {
        ClientSettings {
            agent,
            identity,
            trust,
            hello,
            heartbeat_interval: Duration::from_millis(100),
            heartbeats: HeartbeatSource::Link,
            command_timeout: Duration::from_secs(1),
            backoff: Backoff::default(),
            observe_only: false,
        }
    }
}

/// Who sends the heartbeats. A heartbeat tells the agent's watchdog that the station is alive, so it must
/// come from whatever the watchdog is meant to watch.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeartbeatSource {
    /// The link's own task, every [`ClientSettings::heartbeat_interval`]: proves only that the network
    /// task runs (monitors, tests of the link itself).
    Link,
    /// The caller, through [`StationLink::send_datagram`]: the station's control loop sends the core's
    /// heartbeats, so a stalled control loop starves the agent's watchdog even while the network task
    /// runs. The link stamps each with its own clock, so round trips are still measured.
    Caller,
}

/// Whether this station may control the agent.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum ControlState {
    /// Not connected, or the handshake has not finished.
    #[default]
    NotConnected,
    /// The handshake agreed and this station controls the robot.
    Allowed,
    /// The handshake agreed but another station controls the robot (or nobody does since it released
    /// or left): read-only until this one takes control.
    ReadOnly {
        /// The fingerprint (hex) of the station in control, if any.
        holder: Option<String>,
    },
    /// The handshake disagreed: telemetry only, for this reason.
    TelemetryOnly(String),
}

/// Everything the operator wants to know about the link.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LinkStatistics {
    /// Round trip, loss, rate, staleness, clock offset.
    pub health: HealthSnapshot,
    /// Inputs dropped on this link, by category.
    pub drops: DropCounts,
    /// Whether a QUIC connection is open.
    pub connected: bool,
    /// Connections made since start (the first included).
    pub connections: u64,
    /// Heartbeats sent.
    pub heartbeats_sent: u64,
    /// Control permission.
    pub control: ControlState,
    /// The last connection error, for the operator.
    pub last_error: Option<String>,
    /// The last connection error, classified.
    pub failure: Option<LinkFailure>,
    /// Connection attempts since the last one that reached an agreed handshake (the current one
    /// included), for "retry N".
    pub attempts: u64,
}

struct Live {
    connection: quinn::Connection,
    commands: mpsc::UnboundedSender<CommandEnvelope>,
}

struct Shared {
    started: Instant,
    health: Mutex<LinkHealth>,
    frames: watch::Sender<Option<SensorFrame>>,
    events: broadcast::Sender<AgentEvent>,
    live: Mutex<Option<Live>>,
    control: Mutex<ControlState>,
    counters: Arc<DropCounters>,
    pending: Mutex<HashMap<u64, oneshot::Sender<Reply>>>,
    next_id: AtomicU64,
    connections: AtomicU64,
    heartbeats_sent: AtomicU64,
    last_error: Mutex<Option<String>>,
    failure: Mutex<Option<LinkFailure>>,
    attempts: AtomicU64,
    stopping: AtomicBool,
    robot: Mutex<Option<RobotIdentity>>,
    agent_software: Mutex<Option<String>>,
}

impl Shared {
    fn now(&self) -> Duration {
        self.started.elapsed()
    }

    fn set_control(&self, state: ControlState) {
        if let Ok(mut control) = self.control.lock() {
            *control = state;
        }
    }

    fn set_failure(&self, failure: LinkFailure, agent: SocketAddr) {
        if let Ok(mut last) = self.last_error.lock() {
            *last = Some(failure.describe(agent));
        }
        if let Ok(mut last) = self.failure.lock() {
            *last = Some(failure);
        }
    }
}

/// A running station link. Dropping it stops the connection task.
pub struct StationLink {
    shared: Arc<Shared>,
    task: tokio::task::JoinHandle<()>,
    command_timeout: Duration,
    endpoint: quinn::Endpoint,
}

impl std::fmt::Debug for StationLink {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter
            .debug_struct("StationLink")
            .field("statistics", &self.statistics())
            .finish()
    }
}

impl Drop for StationLink {
    fn drop(&mut self) {
        self.shutdown();
    }
}

impl StationLink {
    /// Start connecting to the agent on `runtime`; returns at once.
    pub fn start(settings: ClientSettings, runtime: &tokio::runtime::Handle) -> Result<Self, LinkError> {
        let counters = Arc::new(DropCounters::default());
        let config = transport::client_config(&settings.identity, settings.trust.clone(), &counters)?;
        let endpoint = {
            let _guard = runtime.enter();
            let mut endpoint = transport::client_endpoint(settings.agent)?;
            endpoint.set_default_client_config(config);
            endpoint
        };
        let shared = Arc::new(Shared {
            started: Instant::now(),
            health: Mutex::new(LinkHealth::default()),
            frames: watch::channel(None).0,
            events: broadcast::channel(256).0,
            live: Mutex::new(None),
            control: Mutex::new(ControlState::NotConnected),
            counters,
            pending: Mutex::new(HashMap::new()),
            next_id: AtomicU64::new(1),
            connections: AtomicU64::new(0),
            heartbeats_sent: AtomicU64::new(0),
            last_error: Mutex::new(None),
            failure: Mutex::new(None),
            attempts: AtomicU64::new(0),
            stopping: AtomicBool::new(false),
            robot: Mutex::new(None),
            agent_software: Mutex::new(None),
        });
        let command_timeout = settings.command_timeout;
        let task = runtime.spawn(run(endpoint.clone(), settings, Arc::clone(&shared)));
        Ok(StationLink {
            shared,
            task,
            command_timeout,
            endpoint,
        })
    }

    /// The newest sensor frame, if any has arrived. Never blocks.
    pub fn latest_frame(&self) -> Option<SensorFrame> {
        *self.shared.frames.borrow()
    }

    /// A receiver that wakes on every new frame.
    pub fn subscribe_frames(&self) -> watch::Receiver<Option<SensorFrame>> {
        self.shared.frames.subscribe()
    }

    /// A receiver of the agent's events.
    pub fn subscribe_events(&self) -> broadcast::Receiver<AgentEvent> {
        self.shared.events.subscribe()
    }

    /// Whether this station may control the agent.
    pub fn control(&self) -> ControlState {
        self.shared
            .control
            .lock()
            .map(|control| control.clone())
            .unwrap_or_default()
    }

    /// Which robot the agent drives, as it said after the last handshake (`None` before it has).
    pub fn robot(&self) -> Option<RobotIdentity> {
        self.shared.robot.lock().ok().and_then(|robot| robot.clone())
    }

    /// The agent's software as its last `Hello` said (`agent 0.1.0`), `None` before any.
    pub fn agent_software(&self) -> Option<String> {
        self.shared
            .agent_software
            .lock()
            .ok()
            .and_then(|software| software.clone())
    }

    /// A statistics snapshot. Never blocks for long (a few short locks).
    pub fn statistics(&self) -> LinkStatistics {
        let now = self.shared.now();
        LinkStatistics {
            health: self
                .shared
                .health
                .lock()
                .map(|health| health.snapshot(now))
                .unwrap_or_default(),
            drops: self.shared.counters.snapshot(),
            connected: self.shared.live.lock().is_ok_and(|live| live.is_some()),
            connections: self.shared.connections.load(Ordering::Relaxed),
            heartbeats_sent: self.shared.heartbeats_sent.load(Ordering::Relaxed),
            control: self.control(),
            last_error: self.shared.last_error.lock().ok().and_then(|error| error.clone()),
            failure: self
                .shared
                .failure
                .lock()
                .ok()
                .and_then(|failure| failure.clone()),
            attempts: self.shared.attempts.load(Ordering::Relaxed),
        }
    }

    /// Send `command` and wait for the agent's reply, at most the command timeout. The envelope expires on
    /// the robot no later than that: a command reported here as timed out is never executed afterwards.
    /// Stopping commands ([`Command::is_safe_when_late`]) never expire.
    pub async fn command(&self, command: Command) -> Result<Reply, LinkError> {
        let deadline = tokio::time::Instant::now() + self.command_timeout;
        let timeout_ms = u64::try_from(self.command_timeout.as_millis()).unwrap_or(u64::MAX);
        // A read-only station may still stop the robot, and ask for control.
        let read_only_allowed = matches!(command, Command::EmergencyStop | Command::TakeControl);
        if !(read_only_allowed && matches!(self.control(), ControlState::ReadOnly { .. })) {
            self.ensure_control()?;
        }
        let expires_at_robot_ns = if command.is_safe_when_late() {
            CommandEnvelope::NEVER_EXPIRES
        } else {
            self.robot_expiry(deadline).await?
        };
        let (sender, receiver) = oneshot::channel();
        let id = {
            let live = self.shared.live.lock().map_err(|_| LinkError::NotConnected)?;
            let live = live.as_ref().ok_or(LinkError::NotConnected)?;
            // Taken under the lock that orders the sends, so identifiers reach the stream in increasing
            // order even when several tasks send at once (the agent refuses a smaller one as replayed).
            let id = self.shared.next_id.fetch_add(1, Ordering::Relaxed);
            if let Ok(mut pending) = self.shared.pending.lock() {
                pending.insert(id, sender);
            }
            live.commands
                .send(CommandEnvelope {
                    id,
                    command,
                    expires_at_robot_ns,
                })
                .map_err(|_| LinkError::NotConnected)?;
            id
        };
        let result = tokio::time::timeout_at(deadline, receiver).await;
        if let Ok(mut pending) = self.shared.pending.lock() {
            pending.remove(&id);
        }
        match result {
            Ok(Ok(reply)) => Ok(reply),
            Ok(Err(_)) => Err(LinkError::NotConnected),
            Err(_) => Err(LinkError::Timeout { id, timeout_ms }),
        }
    }

    /// The robot time at which a command sent now must expire so that it cannot run after `deadline`.
    /// Waits for the first heartbeat echo of a new connection (10 Hz), at most until `deadline`.
    async fn robot_expiry(&self, deadline: tokio::time::Instant) -> Result<u64, LinkError> {
        loop {
            let clock = self
                .shared
                .health
                .lock()
                .ok()
                .and_then(|health| health.robot_clock());
            if let Some(clock) = clock {
                let give_up =
                    self.shared.now() + deadline.saturating_duration_since(tokio::time::Instant::now());
                return Ok(clock.earliest_robot_time_ns(give_up));
            }
            if tokio::time::Instant::now() >= deadline {
                return Err(LinkError::RobotClockUnknown {
                    waited_ms: u64::try_from(self.command_timeout.as_millis()).unwrap_or(u64::MAX),
                });
            }
            tokio::time::sleep(Duration::from_millis(5)).await;
        }
    }

    /// Send a datagram: a correction, or with [`HeartbeatSource::Caller`] a heartbeat. A heartbeat's
    /// `station_time_ns` is replaced by the link's own clock, against which its echo's round trip is
    /// measured; with [`HeartbeatSource::Link`] the link sends its own and a heartbeat passed here is sent
    /// as well, harmlessly.
    pub fn send_datagram(&self, datagram: &StationDatagram) -> Result<(), LinkError> {
        if matches!(
            datagram,
            StationDatagram::Correction { .. }
                | StationDatagram::WalkVelocity { .. }
                | StationDatagram::FootPlacement { .. }
        ) {
            self.ensure_control()?;
        }
        let live = self.shared.live.lock().map_err(|_| LinkError::NotConnected)?;
        let live = live.as_ref().ok_or(LinkError::NotConnected)?;
        let StationDatagram::Heartbeat { sequence, .. } = *datagram else {
            return send_datagram(&live.connection, datagram, &mut Vec::new());
        };
        let stamped = StationDatagram::Heartbeat {
            sequence,
            station_time_ns: u64::try_from(self.shared.now().as_nanos()).unwrap_or(u64::MAX),
        };
        send_datagram(&live.connection, &stamped, &mut Vec::new())?;
        self.shared.heartbeats_sent.fetch_add(1, Ordering::Relaxed);
        if let Ok(mut health) = self.shared.health.lock() {
            health.heartbeat_sent();
        }
        Ok(())
    }

    fn ensure_control(&self) -> Result<(), LinkError> {
        match self.control() {
            ControlState::Allowed => Ok(()),
            ControlState::NotConnected => Err(LinkError::NotConnected),
            ControlState::ReadOnly { holder } => {
                self.shared.counters.refused_control();
                Err(LinkError::NotInControl { holder })
            }
            ControlState::TelemetryOnly(reason) => {
                self.shared.counters.refused_control();
                Err(LinkError::ControlRefused { reason })
            }
        }
    }

    /// After [`StationLink::shutdown`]: wait (at most `timeout`) until the close has left, so the agent
    /// learns at once that this station is gone instead of after its idle timeout, and hands control to
    /// this station's next connection without delay.
    pub async fn wait_closed(&self, timeout: Duration) {
        let _ = tokio::time::timeout(timeout, self.endpoint.wait_idle()).await;
    }

    /// Stop: close the connection and end the task.
    pub fn shutdown(&self) {
        self.shared.stopping.store(true, Ordering::Relaxed);
        if let Ok(live) = self.shared.live.lock()
            && let Some(live) = live.as_ref()
        {
            live.connection.close(0u32.into(), b"station stopping");
        }
        self.task.abort();
    }
}

async fn run(endpoint: quinn::Endpoint, settings: ClientSettings, shared: Arc<Shared>) {
    let seed = u64::from(std::process::id()) ^ u64::from(settings.agent.port()).rotate_left(32);
    let mut backoff = settings.backoff.clone().seeded(seed);
    let station = settings.identity.fingerprint().to_string();
    while !shared.stopping.load(Ordering::Relaxed) {
        shared.attempts.fetch_add(1, Ordering::Relaxed);
        let end = session(&endpoint, &settings, &shared, &station).await;
        if end.established {
            // Only a connection that got as far as an agreed handshake proves the settings right.
            backoff.reset();
            shared.attempts.store(0, Ordering::Relaxed);
        }
        if end.failure.needs_an_operator() {
            backoff.slowest();
        }
        shared.set_failure(end.failure, settings.agent);
        if let Ok(mut live) = shared.live.lock() {
            *live = None;
        }
        shared.set_control(ControlState::NotConnected);
        if let Ok(mut pending) = shared.pending.lock() {
            pending.clear();
        }
        tokio::time::sleep(backoff.next_delay()).await;
    }
}

/// How one connection attempt ended.
struct SessionEnd {
    failure: LinkFailure,
    /// Whether the handshake had agreed (the connection worked for a while).
    established: bool,
}

impl SessionEnd {
    fn before_handshake(failure: LinkFailure) -> SessionEnd {
        SessionEnd {
            failure,
            established: false,
        }
    }
}

/// The failure of an open connection that broke: QUIC's own close reason if it has one (the robot may
/// have refused this station's certificate after the QUIC handshake), else `error`.
fn failure_of(
    connection: &quinn::Connection,
    station: &str,
    established: bool,
    error: &LinkError,
) -> LinkFailure {
    match connection.close_reason() {
        Some(reason) => LinkFailure::of(&reason, station, established),
        None => LinkFailure::Other(error.to_string()),
    }
}

async fn session(
    endpoint: &quinn::Endpoint,
    settings: &ClientSettings,
    shared: &Arc<Shared>,
    station: &str,
) -> SessionEnd {
    let address = settings.agent;
    let connecting = match endpoint.connect(address, transport::SERVER_NAME) {
        Ok(connecting) => connecting,
        Err(error) => return SessionEnd::before_handshake(LinkFailure::Other(error.to_string())),
    };
    let connection = match connecting.await {
        Ok(connection) => connection,
        Err(error) => return SessionEnd::before_handshake(LinkFailure::of(&error, station, false)),
    };
    let (send, receive) = match connection.open_bi().await {
        Ok(stream) => stream,
        Err(error) => return SessionEnd::before_handshake(LinkFailure::of(&error, station, false)),
    };
    let mut writer = MessageWriter::<StationMessage>::new(send);
    let mut reader = MessageReader::<AgentMessage>::new(receive, Arc::clone(&shared.counters));
    let control = if settings.observe_only {
        ControlState::TelemetryOnly("observer: no handshake sent".into())
    } else {
        match handshake(&mut writer, &mut reader, &settings.hello, shared).await {
            Ok(control) => control,
            Err(error) => {
                // A refusal of our certificate arrives as the connection's close just after the QUIC
                // handshake; give it a moment to land so it is reported as what it is.
                let _ = tokio::time::timeout(Duration::from_millis(200), connection.closed()).await;
                return SessionEnd::before_handshake(failure_of(&connection, station, false, &error));
            }
        }
    };
    shared.connections.fetch_add(1, Ordering::Relaxed);
    if let Ok(mut health) = shared.health.lock() {
        health.reconnected();
    }
    let (commands, mut outgoing) = mpsc::unbounded_channel::<CommandEnvelope>();
    if let Ok(mut live) = shared.live.lock() {
        *live = Some(Live {
            connection: connection.clone(),
            commands,
        });
    }
    shared.set_control(control);

    let heartbeat = tokio::spawn(heartbeats(
        connection.clone(),
        Arc::clone(shared),
        settings.heartbeat_interval,
        settings.heartbeats,
    ));
    let datagrams = tokio::spawn(datagrams(connection.clone(), Arc::clone(shared)));
    let replies = tokio::spawn(replies(reader, Arc::clone(shared)));
    let commands = tokio::spawn(async move {
        while let Some(envelope) = outgoing.recv().await {
            if writer.send(&StationMessage::Command(envelope)).await.is_err() {
                break;
            }
        }
    });
    let reason = connection.closed().await;
    for task in [heartbeat, datagrams, replies, commands] {
        task.abort();
    }
    SessionEnd {
        failure: LinkFailure::of(&reason, station, true),
        established: !settings.observe_only,
    }
}

async fn handshake(
    writer: &mut MessageWriter<StationMessage>,
    reader: &mut MessageReader<AgentMessage>,
    hello: &Hello,
    shared: &Shared,
) -> Result<ControlState, LinkError> {
    writer.send(&StationMessage::Hello(hello.clone())).await?;
    let agent_hello = tokio::time::timeout(HANDSHAKE_TIMEOUT, async {
        loop {
            match reader.next().await? {
                Some(AgentMessage::Hello(hello)) => return Ok(hello),
                Some(_) => continue,
                None => return Err(LinkError::Handshake("the agent closed the stream".into())),
            }
        }
    })
    .await
    .map_err(|_| LinkError::Handshake("no Hello from the agent within 2 s".into()))??;
    if let Ok(mut software) = shared.agent_software.lock() {
        *software = Some(agent_hello.software.clone());
    }
    if let Some(reason) = compare(hello, &agent_hello) {
        return Ok(ControlState::TelemetryOnly(reason));
    }
    // After an agreed Hello the agent says which robot it drives and whether this station controls it.
    let notice = tokio::time::timeout(HANDSHAKE_TIMEOUT, async {
        loop {
            match reader.next().await? {
                Some(AgentMessage::Event(AgentEvent::Control(notice))) => return Ok(notice),
                Some(AgentMessage::Robot(identity)) => {
                    if let Ok(mut robot) = shared.robot.lock() {
                        *robot = Some(identity);
                    }
                }
                Some(AgentMessage::Event(event)) => {
                    let _ = shared.events.send(event);
                }
                Some(_) => continue,
                None => return Err(LinkError::Handshake("the agent closed the stream".into())),
            }
        }
    })
    .await
    .map_err(|_| {
        LinkError::Handshake("the agent did not say within 2 s whether this station controls it".into())
    })??;
    let state = control_of(&notice);
    let _ = shared.events.send(AgentEvent::Control(notice));
    Ok(state)
}

/// How long each step of the handshake may take.
const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(2);

/// The control state a notice puts this station in.
fn control_of(notice: &ControlNotice) -> ControlState {
    if notice.in_control {
        ControlState::Allowed
    } else {
        ControlState::ReadOnly {
            holder: notice.holder.clone(),
        }
    }
}

fn compare(ours: &Hello, theirs: &Hello) -> Option<String> {
    if ours.protocol_version != theirs.protocol_version {
        return Some(format!(
            "agent speaks protocol version {}, this station {}",
            theirs.protocol_version, ours.protocol_version
        ));
    }
    if ours.schema_hash != theirs.schema_hash {
        let short = |hash: &str| hash.chars().take(12).collect::<String>();
        return Some(format!(
            "agent message schema {} differs from this station's {} ({})",
            short(&theirs.schema_hash),
            short(&ours.schema_hash),
            theirs.software
        ));
    }
    None
}

async fn heartbeats(
    connection: quinn::Connection,
    shared: Arc<Shared>,
    interval: Duration,
    source: HeartbeatSource,
) {
    if source == HeartbeatSource::Caller {
        return;
    }
    let mut ticker = tokio::time::interval(interval);
    ticker.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
    let mut buffer = Vec::new();
    let mut sequence = 0u64;
    loop {
        ticker.tick().await;
        sequence += 1;
        let station_time_ns = u64::try_from(shared.now().as_nanos()).unwrap_or(u64::MAX);
        let heartbeat = StationDatagram::Heartbeat {
            sequence,
            station_time_ns,
        };
        if send_datagram(&connection, &heartbeat, &mut buffer).is_ok() {
            shared.heartbeats_sent.fetch_add(1, Ordering::Relaxed);
            if let Ok(mut health) = shared.health.lock() {
                health.heartbeat_sent();
            }
        }
    }
}

async fn datagrams(connection: quinn::Connection, shared: Arc<Shared>) {
    let mut last_sequence: Option<u64> = None;
    while let Ok(datagram) = receive_datagram::<AgentDatagram>(&connection, &shared.counters).await {
        let now = shared.now();
        match datagram {
            AgentDatagram::Sensors(frame) => {
                // Latest value wins: an older frame arriving late is counted, not shown.
                if last_sequence.is_some_and(|last| frame.sequence <= last) {
                    shared.counters.replayed();
                    continue;
                }
                last_sequence = Some(frame.sequence);
                if let Ok(mut health) = shared.health.lock() {
                    health.frame(now, frame.sequence);
                }
                shared.frames.send_replace(Some(frame));
            }
            AgentDatagram::HeartbeatEcho {
                station_time_ns,
                robot_time_ns,
                ..
            } => {
                if let Ok(mut health) = shared.health.lock() {
                    health.echo(
                        now,
                        Duration::from_nanos(station_time_ns),
                        Duration::from_nanos(robot_time_ns),
                    );
                }
            }
        }
    }
}

async fn replies(mut reader: MessageReader<AgentMessage>, shared: Arc<Shared>) {
    while let Ok(Some(message)) = reader.next().await {
        match message {
            AgentMessage::Reply(reply) => {
                let id = match &reply {
                    Reply::Ack { id } | Reply::Nack { id, .. } => *id,
                };
                let waiting = shared
                    .pending
                    .lock()
                    .ok()
                    .and_then(|mut pending| pending.remove(&id));
                match waiting {
                    Some(sender) => {
                        let _ = sender.send(reply);
                    }
                    None => shared.counters.replayed(),
                }
            }
            AgentMessage::Event(event) => {
                if let AgentEvent::Control(notice) = &event {
                    shared.set_control(control_of(notice));
                }
                let _ = shared.events.send(event);
            }
            AgentMessage::Robot(identity) => {
                if let Ok(mut robot) = shared.robot.lock() {
                    *robot = Some(identity);
                }
            }
            AgentMessage::Hello(_) => {}
        }
    }
}
