//! A seeded, fault-injecting UDP relay for loopback tests: the kernel here has no netem, so the faults are
//! made in-process. The station sends to [`FaultProxy::local_addr`] instead of the agent; the relay
//! forwards each datagram to the agent's QUIC socket and the answers back, losing, delaying, jittering,
//! duplicating, reordering or corrupting them as its [`Faults`] say, and dropping everything during an
//! outage. It can also keep copies of what it forwarded and inject them again later, to replay packets.
//!
//! It is bounded on purpose: it relays only datagrams from loopback addresses, holds at most
//! [`QUEUE_CAPACITY`] datagrams in flight per direction, and its two threads stop when it is dropped.
//! It serves one station at a time (the newest loopback sender); that is all the tests need.

use std::collections::BinaryHeap;
use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Datagrams held in one direction's delay queue at most; more are dropped and counted as overflow.
pub const QUEUE_CAPACITY: usize = 4096;

/// Datagrams kept per direction for [`FaultProxy::replay_captured`].
pub const CAPTURE_CAPACITY: usize = 4096;

/// How long a relay thread waits for a datagram before it checks its queue and the stop flag again.
const POLL_INTERVAL: Duration = Duration::from_millis(2);

/// The largest UDP payload relayed (QUIC stays far below it).
const MAXIMUM_DATAGRAM: usize = 65_535;

/// Which way a datagram travels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// From the station to the agent.
    ToAgent,
    /// From the agent to the station.
    ToStation,
}

/// The faults applied to one direction. Probabilities are in `0..=1` and drawn independently per datagram.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Faults {
    /// Probability that a datagram is dropped.
    pub loss: f64,
    /// Fixed delay added to every datagram.
    pub delay: Duration,
    /// Extra delay drawn uniformly from `0..=jitter` per datagram (datagrams may overtake each other).
    pub jitter: Duration,
    /// Probability that a datagram is sent twice.
    pub duplication: f64,
    /// Probability that a datagram is held back by [`Faults::reorder_delay`], so later ones overtake it.
    pub reordering: f64,
    /// How long a reordered datagram is held back.
    pub reorder_delay: Duration,
    /// Probability that one random bit of a datagram is flipped.
    pub corruption: f64,
}

impl Faults {
    /// No faults: a plain relay.
    pub fn none() -> Self {
        Faults::default()
    }

    /// Only random loss.
    pub fn loss(probability: f64) -> Self {
        Faults {
            loss: probability,
            ..Faults::default()
        }
    }
}

/// Why the relay could not start.
// A hand-written error rather than thiserror: this file is the only library code of the `tests` package,
// and one enum does not justify another dependency there.
#[derive(Debug)]
pub enum ProxyError {
    /// A probability outside `0..=1` (or NaN), naming the field.
    Probability {
        /// The field of [`Faults`].
        field: &'static str,
        /// Its value.
        value: f64,
    },
    /// The agent address is not a loopback address.
    NotLoopback(SocketAddr),
    /// A socket or thread could not be set up.
    Io {
        /// What was being set up.
        what: &'static str,
        /// The cause.
        source: std::io::Error,
    },
}

impl std::fmt::Display for ProxyError {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ProxyError::Probability { field, value } => {
                write!(
                    formatter,
                    "fault probability `{field}` = {value} is not within 0..=1"
                )
            }
            ProxyError::NotLoopback(address) => {
                write!(
                    formatter,
                    "the fault proxy only relays to loopback, not {address}"
                )
            }
            ProxyError::Io { what, source } => write!(formatter, "fault proxy: {what}: {source}"),
        }
    }
}

impl std::error::Error for ProxyError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            ProxyError::Io { source, .. } => Some(source),
            _ => None,
        }
    }
}

/// What one direction did, since the relay started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct DirectionCounts {
    /// Datagrams received from the sender.
    pub received: u64,
    /// Datagrams sent on (duplicates and replays included).
    pub forwarded: u64,
    /// Dropped by random loss.
    pub lost: u64,
    /// Dropped because the outage switch was on.
    pub outage_dropped: u64,
    /// Extra copies sent.
    pub duplicated: u64,
    /// Held back so that later datagrams overtook them.
    pub reordered: u64,
    /// Had one bit flipped (counted when the fault is applied, before any delay).
    pub corrupted: u64,
    /// Sent on with a bit flipped (counted when sent, so it never runs ahead of `forwarded`).
    pub forwarded_tampered: u64,
    /// Injected again by [`FaultProxy::replay_captured`].
    pub replayed: u64,
    /// Dropped because the delay queue was full.
    pub overflowed: u64,
    /// Refused because they came from a non-loopback address (or, towards the station, before any
    /// station had spoken).
    pub refused: u64,
}

/// Both directions' counts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ProxyCounts {
    /// Station → agent.
    pub to_agent: DirectionCounts,
    /// Agent → station.
    pub to_station: DirectionCounts,
}

#[derive(Debug, Default)]
struct AtomicCounts {
    received: AtomicU64,
    forwarded: AtomicU64,
    lost: AtomicU64,
    outage_dropped: AtomicU64,
    duplicated: AtomicU64,
    reordered: AtomicU64,
    corrupted: AtomicU64,
    forwarded_tampered: AtomicU64,
    replayed: AtomicU64,
    overflowed: AtomicU64,
    refused: AtomicU64,
}

impl AtomicCounts {
    fn snapshot(&self) -> DirectionCounts {
        let load = |counter: &AtomicU64| counter.load(Ordering::Relaxed);
        DirectionCounts {
            received: load(&self.received),
            forwarded: load(&self.forwarded),
            lost: load(&self.lost),
            outage_dropped: load(&self.outage_dropped),
            duplicated: load(&self.duplicated),
            reordered: load(&self.reordered),
            corrupted: load(&self.corrupted),
            forwarded_tampered: load(&self.forwarded_tampered),
            replayed: load(&self.replayed),
            overflowed: load(&self.overflowed),
            refused: load(&self.refused),
        }
    }
}

fn bump(counter: &AtomicU64) {
    counter.fetch_add(1, Ordering::Relaxed);
}

/// One direction's settings, counters and captured datagrams, shared with its thread.
#[derive(Debug, Default)]
struct Lane {
    faults: Mutex<Faults>,
    counts: AtomicCounts,
    capture: AtomicBool,
    captured: Mutex<Vec<Vec<u8>>>,
    replay: Mutex<Vec<Vec<u8>>>,
}

#[derive(Debug)]
struct Shared {
    to_agent: Lane,
    to_station: Lane,
    outage: AtomicBool,
    stop: AtomicBool,
    station: Mutex<Option<SocketAddr>>,
}

impl Shared {
    fn lane(&self, direction: Direction) -> &Lane {
        match direction {
            Direction::ToAgent => &self.to_agent,
            Direction::ToStation => &self.to_station,
        }
    }
}

/// SplitMix64: tiny, seeded and good enough to decide which datagram to drop.
#[derive(Debug, Clone)]
struct Random(u64);

impl Random {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut value = self.0;
        value = (value ^ (value >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        value = (value ^ (value >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        value ^ (value >> 31)
    }

    /// Uniform in `0..1`.
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }

    fn chance(&mut self, probability: f64) -> bool {
        probability > 0.0 && self.unit() < probability
    }

    fn below(&mut self, bound: u64) -> u64 {
        if bound == 0 { 0 } else { self.next() % bound }
    }
}

/// A datagram waiting for its release time; the heap pops the earliest first, ties in arrival order.
#[derive(Debug, PartialEq, Eq)]
struct Pending {
    release: Instant,
    order: u64,
    bytes: Vec<u8>,
    tampered: bool,
}

impl Ord for Pending {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        (other.release, other.order).cmp(&(self.release, self.order))
    }
}

impl PartialOrd for Pending {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// The running relay. Dropping it stops both threads and closes its sockets.
#[derive(Debug)]
pub struct FaultProxy {
    local_addr: SocketAddr,
    shared: Arc<Shared>,
    threads: Vec<JoinHandle<()>>,
}

fn check_probability(field: &'static str, value: f64) -> Result<(), ProxyError> {
    if (0.0..=1.0).contains(&value) {
        Ok(())
    } else {
        Err(ProxyError::Probability { field, value })
    }
}

fn validate(faults: &Faults) -> Result<(), ProxyError> {
    check_probability("loss", faults.loss)?;
    check_probability("duplication", faults.duplication)?;
    check_probability("reordering", faults.reordering)?;
    check_probability("corruption", faults.corruption)
}

impl FaultProxy {
    /// Relay between a station (which sends to [`FaultProxy::local_addr`]) and the agent at `agent`,
    /// applying `faults` in both directions, with every random choice drawn from `seed`.
    pub fn start(agent: SocketAddr, faults: Faults, seed: u64) -> Result<Self, ProxyError> {
        if !agent.ip().is_loopback() {
            return Err(ProxyError::NotLoopback(agent));
        }
        validate(&faults)?;
        let io = |what: &'static str| move |source| ProxyError::Io { what, source };
        let front = UdpSocket::bind("127.0.0.1:0").map_err(io("binding the station side"))?;
        let back = UdpSocket::bind("127.0.0.1:0").map_err(io("binding the agent side"))?;
        back.connect(agent).map_err(io("connecting to the agent"))?;
        for socket in [&front, &back] {
            socket
                .set_read_timeout(Some(POLL_INTERVAL))
                .map_err(io("setting the read timeout"))?;
        }
        let local_addr = front.local_addr().map_err(io("reading the local address"))?;
        let shared = Arc::new(Shared {
            to_agent: Lane::default(),
            to_station: Lane::default(),
            outage: AtomicBool::new(false),
            stop: AtomicBool::new(false),
            station: Mutex::new(None),
        });
        for direction in [Direction::ToAgent, Direction::ToStation] {
            if let Ok(mut lane_faults) = shared.lane(direction).faults.lock() {
                *lane_faults = faults;
            }
        }
        let front_clone = front.try_clone().map_err(io("cloning the station side"))?;
        let back_clone = back.try_clone().map_err(io("cloning the agent side"))?;
        let mut threads = Vec::new();
        let to_agent = Relay {
            direction: Direction::ToAgent,
            receive: front,
            send: back_clone,
            shared: Arc::clone(&shared),
            random: Random(seed ^ 0xA5A5_0000_0000_0001),
        };
        let to_station = Relay {
            direction: Direction::ToStation,
            receive: back,
            send: front_clone,
            shared: Arc::clone(&shared),
            random: Random(seed ^ 0x5A5A_0000_0000_0002),
        };
        for relay in [to_agent, to_station] {
            let name = format!("fault-proxy-{:?}", relay.direction);
            let thread = std::thread::Builder::new()
                .name(name)
                .spawn(move || relay.run())
                .map_err(io("spawning a relay thread"))?;
            threads.push(thread);
        }
        Ok(FaultProxy {
            local_addr,
            shared,
            threads,
        })
    }

    /// Where the station should send (instead of the agent's address).
    pub fn local_addr(&self) -> SocketAddr {
        self.local_addr
    }

    /// Replace the faults of both directions.
    pub fn set_faults(&self, faults: Faults) -> Result<(), ProxyError> {
        self.set_direction_faults(Direction::ToAgent, faults)?;
        self.set_direction_faults(Direction::ToStation, faults)
    }

    /// Replace the faults of one direction.
    pub fn set_direction_faults(&self, direction: Direction, faults: Faults) -> Result<(), ProxyError> {
        validate(&faults)?;
        if let Ok(mut lane_faults) = self.shared.lane(direction).faults.lock() {
            *lane_faults = faults;
        }
        Ok(())
    }

    /// Switch the outage on (every datagram in both directions is dropped) or off.
    pub fn set_outage(&self, outage: bool) {
        self.shared.outage.store(outage, Ordering::Relaxed);
    }

    /// Start or stop keeping copies of the datagrams received in `direction` (as received, before faults).
    pub fn set_capture(&self, direction: Direction, capture: bool) {
        self.shared
            .lane(direction)
            .capture
            .store(capture, Ordering::Relaxed);
    }

    /// Inject every captured datagram of `direction` again, in order, as an attacker replaying recorded
    /// packets would. Returns how many were queued. Replays bypass the faults and the outage.
    pub fn replay_captured(&self, direction: Direction) -> usize {
        let lane = self.shared.lane(direction);
        let captured = lane
            .captured
            .lock()
            .map(|captured| captured.clone())
            .unwrap_or_default();
        let count = captured.len();
        if let Ok(mut replay) = lane.replay.lock() {
            replay.extend(captured);
        }
        count
    }

    /// What both directions did so far.
    pub fn counts(&self) -> ProxyCounts {
        ProxyCounts {
            to_agent: self.shared.to_agent.counts.snapshot(),
            to_station: self.shared.to_station.counts.snapshot(),
        }
    }
}

impl Drop for FaultProxy {
    fn drop(&mut self) {
        self.shared.stop.store(true, Ordering::Relaxed);
        for thread in self.threads.drain(..) {
            let _ = thread.join();
        }
    }
}

/// One direction's thread: receive, decide, queue, release when due.
struct Relay {
    direction: Direction,
    receive: UdpSocket,
    send: UdpSocket,
    shared: Arc<Shared>,
    random: Random,
}

impl Relay {
    fn run(mut self) {
        let mut queue = BinaryHeap::<Pending>::new();
        let mut order = 0u64;
        let mut buffer = vec![0u8; MAXIMUM_DATAGRAM];
        while !self.shared.stop.load(Ordering::Relaxed) {
            if let Some(bytes) = self.receive_one(&mut buffer) {
                self.admit(bytes, &mut queue, &mut order);
            }
            self.inject_replays(&mut queue, &mut order);
            self.release_due(&mut queue);
        }
    }

    fn lane(&self) -> &Lane {
        self.shared.lane(self.direction)
    }

    fn receive_one(&self, buffer: &mut [u8]) -> Option<Vec<u8>> {
        let (length, sender) = match self.direction {
            Direction::ToAgent => self.receive.recv_from(buffer).ok()?,
            Direction::ToStation => {
                let length = self.receive.recv(buffer).ok()?;
                (length, self.receive.peer_addr().ok()?)
            }
        };
        if !sender.ip().is_loopback() {
            bump(&self.lane().counts.refused);
            return None;
        }
        if self.direction == Direction::ToAgent
            && let Ok(mut station) = self.shared.station.lock()
        {
            *station = Some(sender);
        }
        bump(&self.lane().counts.received);
        Some(buffer[..length].to_vec())
    }

    fn admit(&mut self, mut bytes: Vec<u8>, queue: &mut BinaryHeap<Pending>, order: &mut u64) {
        let lane = self.shared.lane(self.direction);
        if lane.capture.load(Ordering::Relaxed)
            && let Ok(mut captured) = lane.captured.lock()
            && captured.len() < CAPTURE_CAPACITY
        {
            captured.push(bytes.clone());
        }
        if self.shared.outage.load(Ordering::Relaxed) {
            bump(&lane.counts.outage_dropped);
            return;
        }
        let faults = lane.faults.lock().map(|faults| *faults).unwrap_or_default();
        if self.random.chance(faults.loss) {
            bump(&lane.counts.lost);
            return;
        }
        let tampered = !bytes.is_empty() && self.random.chance(faults.corruption);
        if tampered {
            let bit = self.random.below(bytes.len() as u64 * 8);
            let index = (bit / 8) as usize;
            bytes[index] ^= 1 << (bit % 8);
            bump(&lane.counts.corrupted);
        }
        let jitter_ns = u64::try_from(faults.jitter.as_nanos()).unwrap_or(u64::MAX);
        let mut delay = faults.delay + Duration::from_nanos(self.random.below(jitter_ns.saturating_add(1)));
        if self.random.chance(faults.reordering) {
            delay += faults.reorder_delay;
            bump(&lane.counts.reordered);
        }
        let copies = if self.random.chance(faults.duplication) {
            bump(&lane.counts.duplicated);
            2
        } else {
            1
        };
        let release = Instant::now() + delay;
        for _ in 0..copies {
            if queue.len() >= QUEUE_CAPACITY {
                bump(&lane.counts.overflowed);
                return;
            }
            *order += 1;
            queue.push(Pending {
                release,
                order: *order,
                bytes: bytes.clone(),
                tampered,
            });
        }
    }

    fn inject_replays(&self, queue: &mut BinaryHeap<Pending>, order: &mut u64) {
        let lane = self.lane();
        let replays = match lane.replay.lock() {
            Ok(mut replay) if !replay.is_empty() => std::mem::take(&mut *replay),
            _ => return,
        };
        let now = Instant::now();
        for bytes in replays {
            if queue.len() >= QUEUE_CAPACITY {
                bump(&lane.counts.overflowed);
                continue;
            }
            bump(&lane.counts.replayed);
            *order += 1;
            queue.push(Pending {
                release: now,
                order: *order,
                bytes,
                tampered: false,
            });
        }
    }

    fn release_due(&self, queue: &mut BinaryHeap<Pending>) {
        let now = Instant::now();
        while queue.peek().is_some_and(|pending| pending.release <= now) {
            let Some(pending) = queue.pop() else {
                break;
            };
            let sent = match self.direction {
                Direction::ToAgent => self.send.send(&pending.bytes).is_ok(),
                Direction::ToStation => {
                    let station = self.shared.station.lock().ok().and_then(|station| *station);
                    match station {
                        Some(address) => self.send.send_to(&pending.bytes, address).is_ok(),
                        None => {
                            bump(&self.lane().counts.refused);
                            false
                        }
                    }
                }
            };
            if sent {
                bump(&self.lane().counts.forwarded);
                if pending.tampered {
                    bump(&self.lane().counts.forwarded_tampered);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn echo_server() -> (UdpSocket, SocketAddr) {
        let socket = UdpSocket::bind("127.0.0.1:0").expect("bind");
        socket
            .set_read_timeout(Some(Duration::from_millis(200)))
            .expect("timeout");
        let address = socket.local_addr().expect("address");
        (socket, address)
    }

    fn client(proxy: &FaultProxy) -> UdpSocket {
        let socket = UdpSocket::bind("127.0.0.1:0").expect("bind");
        socket
            .set_read_timeout(Some(Duration::from_millis(200)))
            .expect("timeout");
        socket.connect(proxy.local_addr()).expect("connect");
        socket
    }

    fn received(server: &UdpSocket, count: usize) -> Vec<Vec<u8>> {
        let mut buffer = [0u8; 2048];
        let mut out = Vec::new();
        while out.len() < count {
            match server.recv(&mut buffer) {
                Ok(length) => out.push(buffer[..length].to_vec()),
                Err(_) => break,
            }
        }
        out
    }

    #[test]
    fn a_clean_relay_forwards_both_ways_in_order() {
        let (server, address) = echo_server();
        let proxy = FaultProxy::start(address, Faults::none(), 1).expect("proxy");
        let station = client(&proxy);
        for index in 0..20u8 {
            station.send(&[index; 8]).expect("send");
        }
        let mut buffer = [0u8; 64];
        let mut agent_side = None;
        for index in 0..20u8 {
            let (length, from) = server.recv_from(&mut buffer).expect("relayed");
            assert_eq!(&buffer[..length], &[index; 8]);
            agent_side = Some(from);
        }
        // The agent answers whoever sent to it: the proxy's agent-side socket.
        server
            .send_to(b"answer", agent_side.expect("an address"))
            .expect("answer");
        let length = station.recv(&mut buffer).expect("answer arrives");
        assert_eq!(&buffer[..length], b"answer");
        // The relay counts a datagram just after sending it.
        std::thread::sleep(Duration::from_millis(20));
        let counts = proxy.counts();
        assert_eq!((counts.to_agent.forwarded, counts.to_station.forwarded), (20, 1));
    }

    #[test]
    fn loss_is_seeded_and_close_to_its_probability() {
        let run = |seed| {
            let (server, address) = echo_server();
            let proxy = FaultProxy::start(address, Faults::loss(0.3), seed).expect("proxy");
            let station = client(&proxy);
            // Read while sending, so that the receiving socket's buffer never overflows either.
            let reader = std::thread::spawn(move || received(&server, 1000));
            for index in 0..1000u16 {
                station.send(&index.to_le_bytes()).expect("send");
                // Paced, so that the kernel's socket buffers (not the proxy) never drop anything.
                if index % 50 == 49 {
                    std::thread::sleep(Duration::from_millis(2));
                }
            }
            let got = reader.join().expect("reader");
            (proxy.counts().to_agent.lost, got)
        };
        let (lost, got) = run(7);
        assert!((250..=350).contains(&lost), "lost {lost} of 1000 at 30 %");
        assert_eq!(got.len() as u64, 1000 - lost);
        assert_eq!(run(7), (lost, got), "same seed, same drops");
    }

    #[test]
    fn outage_drops_everything_and_corruption_flips_one_bit() {
        let (server, address) = echo_server();
        let proxy = FaultProxy::start(address, Faults::none(), 3).expect("proxy");
        let station = client(&proxy);
        proxy.set_outage(true);
        for _ in 0..10 {
            station.send(&[0u8; 32]).expect("send");
        }
        assert!(received(&server, 1).is_empty());
        assert_eq!(proxy.counts().to_agent.outage_dropped, 10);
        proxy.set_outage(false);
        proxy
            .set_faults(Faults {
                corruption: 1.0,
                ..Faults::none()
            })
            .expect("faults");
        station.send(&[0u8; 32]).expect("send");
        let got = received(&server, 1);
        assert_eq!(got.len(), 1);
        let flipped: u32 = got[0].iter().map(|byte| byte.count_ones()).sum();
        assert_eq!(flipped, 1);
    }

    #[test]
    fn duplication_reordering_and_replay_are_counted() {
        let (server, address) = echo_server();
        let faults = Faults {
            duplication: 1.0,
            ..Faults::none()
        };
        let proxy = FaultProxy::start(address, faults, 5).expect("proxy");
        let station = client(&proxy);
        proxy.set_capture(Direction::ToAgent, true);
        station.send(b"one").expect("send");
        assert_eq!(received(&server, 2).len(), 2);
        assert_eq!(proxy.replay_captured(Direction::ToAgent), 1);
        assert_eq!(received(&server, 1), vec![b"one".to_vec()]);
        proxy
            .set_faults(Faults {
                reordering: 1.0,
                reorder_delay: Duration::from_millis(50),
                ..Faults::none()
            })
            .expect("faults");
        station.send(b"late").expect("send");
        // Let the relay take "late" under the reordering faults before they change.
        std::thread::sleep(Duration::from_millis(10));
        proxy.set_faults(Faults::none()).expect("faults");
        station.send(b"early").expect("send");
        assert_eq!(received(&server, 2), vec![b"early".to_vec(), b"late".to_vec()]);
        let counts = proxy.counts().to_agent;
        assert_eq!((counts.duplicated, counts.replayed, counts.reordered), (1, 1, 1));
    }

    #[test]
    fn bad_settings_are_refused_with_the_field() {
        let address: SocketAddr = "127.0.0.1:9".parse().expect("address");
        let error = FaultProxy::start(address, Faults::loss(f64::NAN), 0).expect_err("NaN");
        assert!(error.to_string().contains("`loss`"), "{error}");
        let remote: SocketAddr = "192.0.2.1:9".parse().expect("address");
        assert!(matches!(
            FaultProxy::start(remote, Faults::none(), 0),
            Err(ProxyError::NotLoopback(_))
        ));
    }
}
