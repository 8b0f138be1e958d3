//! The real robot's body: the LoLA Unix stream socket (normally `/tmp/robocup`).
//!
//! Each cycle LoLA writes one sensor message (896 bytes on a NAO V6) and expects one actuator message back.
//! Messages are cut by their own MessagePack length ([`protocol::lola::FrameSplitter`]), never by a fixed
//! size, so a frame with an extra or a missing key, a truncated frame or stray bytes cost at most that
//! frame: the reader resynchronises on the next one. Every frame LoLA sends gets an answer: a frame that
//! cannot be read is reported as [`BodyError::Unreadable`], which the body loop answers with the last good
//! sensors. When nothing arrives for a cycle the read returns [`BodyError::Silent`], so the watchdog keeps
//! running on a timer whatever LoLA does; after [`SILENCE_BEFORE_RECONNECT`] of silence the socket is
//! reopened. The socket is drained on each read so the freshest message is the one answered (older ones
//! are counted as missed cycles). Nothing here allocates per cycle.

use std::io::{ErrorKind, Read, Write};
use std::os::unix::net::UnixStream;
use std::path::PathBuf;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use protocol::lola::{
    ActuatorMessage, FrameSplitter, Leds, Piece, encode_actuator_message, merge_sensor_message,
};
use protocol::{Actuation, BodySensors, RobotConfig};

use super::{Body, BodyError, Pacing, Unreadable};

/// The socket LoLA serves on a NAO V6.
pub const DEFAULT_SOCKET: &str = "/tmp/robocup";

/// A read returns [`BodyError::Silent`] after this long without a whole frame, so the body loop (and with
/// it the watchdog) runs at least this often: a little more than one 12 ms LoLA cycle.
pub const SILENT_CYCLE: Duration = Duration::from_millis(20);

/// LoLA writes a frame in one go; bytes of a frame that are not followed by the rest within this long are a
/// frame cut short, answered at once rather than left to swallow the next frame. Half a cycle.
pub const PARTIAL_FRAME_TIMEOUT: Duration = Duration::from_millis(6);

/// How long the socket may stay connected and silent before it is reopened.
pub const SILENCE_BEFORE_RECONNECT: Duration = Duration::from_secs(1);

/// Pause between reconnection attempts, so a missing socket does not spin a core.
const RECONNECT_PAUSE: Duration = Duration::from_millis(100);

/// What the LoLA body has seen since the agent started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LolaCounters {
    /// Sensor messages decoded.
    pub frames: u64,
    /// Frames that could not be read (answered with the last good sensors).
    pub unreadable: u64,
    /// Times the reader dropped bytes to find the start of the next frame (after a frame that did not
    /// decode, bytes that cannot start one, or a frame cut short).
    pub resyncs: u64,
    /// Bytes dropped while resynchronising.
    pub dropped_bytes: u64,
    /// Unknown keys skipped.
    pub unknown_keys: u64,
    /// Frames that lacked at least one sensor key (the previous values were kept).
    pub incomplete_frames: u64,
    /// Connections made to the socket.
    pub connections: u64,
}

/// [`LolaCounters`] shared between the body thread, which stores them every cycle (a few relaxed stores, no
/// allocation), and whoever reports them (the status file, the periodic summary).
#[derive(Debug, Default)]
pub struct SharedLolaCounters {
    frames: AtomicU64,
    unreadable: AtomicU64,
    resyncs: AtomicU64,
    dropped_bytes: AtomicU64,
    unknown_keys: AtomicU64,
    incomplete_frames: AtomicU64,
    connections: AtomicU64,
}

impl SharedLolaCounters {
    /// Publish `counters`.
    pub fn store(&self, counters: &LolaCounters) {
        let store = |atomic: &AtomicU64, value: u64| atomic.store(value, Ordering::Relaxed);
        store(&self.frames, counters.frames);
        store(&self.unreadable, counters.unreadable);
        store(&self.resyncs, counters.resyncs);
        store(&self.dropped_bytes, counters.dropped_bytes);
        store(&self.unknown_keys, counters.unknown_keys);
        store(&self.incomplete_frames, counters.incomplete_frames);
        store(&self.connections, counters.connections);
    }

    /// The newest published counters.
    pub fn load(&self) -> LolaCounters {
        let load = |atomic: &AtomicU64| atomic.load(Ordering::Relaxed);
        LolaCounters {
            frames: load(&self.frames),
            unreadable: load(&self.unreadable),
            resyncs: load(&self.resyncs),
            dropped_bytes: load(&self.dropped_bytes),
            unknown_keys: load(&self.unknown_keys),
            incomplete_frames: load(&self.incomplete_frames),
            connections: load(&self.connections),
        }
    }
}

/// The LoLA body.
#[derive(Debug)]
pub struct LolaBody {
    path: PathBuf,
    stream: Option<UnixStream>,
    splitter: FrameSplitter,
    chunk: Vec<u8>,
    output: Vec<u8>,
    sensors: BodySensors,
    config: RobotConfig,
    have_config: bool,
    skipped: u64,
    counters: LolaCounters,
    timeout: Option<Duration>,
    partial_since: Option<Instant>,
    silent_since: Option<Instant>,
    /// Set when a new connection has been made and not yet reported by [`Body::take_connection_news`].
    connected_news: bool,
}

impl LolaBody {
    /// A body on the socket at `path`; it connects on the first read.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        LolaBody {
            path: path.into(),
            stream: None,
            splitter: FrameSplitter::new(),
            chunk: vec![0; 4096],
            output: Vec::with_capacity(1024),
            sensors: BodySensors::default(),
            config: RobotConfig::default(),
            have_config: false,
            skipped: 0,
            counters: LolaCounters::default(),
            timeout: None,
            partial_since: None,
            silent_since: None,
            connected_news: false,
        }
    }

    /// The identification strings from the newest sensor message that carried them.
    pub fn robot_config(&self) -> Option<&RobotConfig> {
        self.have_config.then_some(&self.config)
    }

    /// The counters.
    pub fn counters(&self) -> LolaCounters {
        self.counters
    }

    fn socket_error(&self, source: std::io::Error) -> BodyError {
        BodyError::Socket {
            path: self.path.display().to_string(),
            source,
        }
    }

    fn connect(&mut self) -> Result<(), BodyError> {
        if self.stream.is_none() {
            let stream = UnixStream::connect(&self.path).map_err(|error| {
                std::thread::sleep(RECONNECT_PAUSE);
                self.socket_error(error)
            })?;
            self.splitter.clear();
            self.timeout = None;
            self.partial_since = None;
            self.silent_since = Some(Instant::now());
            self.stream = Some(stream);
            self.counters.connections += 1;
            self.connected_news = true;
        }
        Ok(())
    }

    fn disconnect(&mut self, error: BodyError) -> BodyError {
        self.stream = None;
        self.splitter.clear();
        error
    }

    /// One blocking read of at most `timeout`, then whatever else is already waiting.
    /// `Ok(false)`: the timeout passed with nothing read.
    fn receive(&mut self, timeout: Duration) -> Result<bool, BodyError> {
        let Some(stream) = self.stream.as_mut() else {
            return Err(BodyError::NotConnected("no LoLA socket"));
        };
        let timeout = timeout.max(Duration::from_millis(1));
        if self.timeout != Some(timeout) {
            stream.set_read_timeout(Some(timeout)).map_err(io_error)?;
            self.timeout = Some(timeout);
        }
        loop {
            match stream.read(&mut self.chunk) {
                Ok(0) => return Err(eof()),
                Ok(count) => {
                    self.counters.dropped_bytes += self.splitter.push(&self.chunk[..count]) as u64;
                    break;
                }
                Err(error) if error.kind() == ErrorKind::Interrupted => {}
                Err(error) if matches!(error.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                    return Ok(false);
                }
                Err(error) => return Err(io_error(error)),
            }
        }
        // Drain whatever else is waiting, so the freshest message is answered.
        stream.set_nonblocking(true).map_err(io_error)?;
        let drained = loop {
            match stream.read(&mut self.chunk) {
                Ok(0) => break Err(eof()),
                Ok(count) => self.counters.dropped_bytes += self.splitter.push(&self.chunk[..count]) as u64,
                Err(error) if error.kind() == ErrorKind::WouldBlock => break Ok(true),
                Err(error) if error.kind() == ErrorKind::Interrupted => {}
                Err(error) => break Err(io_error(error)),
            }
        };
        stream.set_nonblocking(false).map_err(io_error)?;
        drained
    }

    /// Decode every complete message pending. `Ok(true)`: at least one decoded (the newest is in
    /// `self.sensors`); `Err`: bytes arrived but none of them decoded.
    fn split(&mut self) -> Result<bool, Unreadable> {
        let mut decoded = 0u64;
        let mut problem = None;
        while let Some(piece) = self.splitter.next_piece() {
            match piece {
                Piece::Message { length } => {
                    let bytes = &self.splitter.pending()[..length];
                    match merge_sensor_message(bytes, &mut self.sensors, &mut self.config) {
                        Ok(update) => {
                            decoded += 1;
                            self.counters.frames += 1;
                            self.counters.unknown_keys += u64::from(update.unknown_keys);
                            if update.missing_keys > 0 {
                                self.counters.incomplete_frames += 1;
                            }
                            self.have_config |= update.config_changed;
                            self.splitter.consume(length);
                        }
                        Err(error) => {
                            self.counters.resyncs += 1;
                            self.counters.dropped_bytes += self.splitter.resync() as u64;
                            problem = Some(Unreadable::Decode(error));
                        }
                    }
                }
                Piece::Garbage { length } => {
                    self.counters.resyncs += 1;
                    self.splitter.consume(length);
                    self.counters.dropped_bytes += length as u64;
                    problem = Some(Unreadable::Garbage { bytes: length });
                }
            }
        }
        self.skipped += decoded.saturating_sub(1);
        match (decoded, problem) {
            (0, Some(problem)) => {
                self.counters.unreadable += 1;
                Err(problem)
            }
            (decoded, _) => Ok(decoded > 0),
        }
    }

    fn read_frame(&mut self) -> Result<BodySensors, BodyError> {
        loop {
            let timeout = match self.partial_since {
                Some(since) => PARTIAL_FRAME_TIMEOUT.saturating_sub(since.elapsed()),
                None => SILENT_CYCLE,
            };
            if !self.receive(timeout)? {
                if self.partial_since.take().is_some() {
                    let bytes = self.splitter.clear();
                    self.counters.resyncs += 1;
                    self.counters.dropped_bytes += bytes as u64;
                    self.counters.unreadable += 1;
                    return Err(BodyError::Unreadable(Unreadable::CutShort { bytes }));
                }
                if self
                    .silent_since
                    .is_some_and(|since| since.elapsed() >= SILENCE_BEFORE_RECONNECT)
                {
                    return Err(BodyError::Socket {
                        path: self.path.display().to_string(),
                        source: ErrorKind::TimedOut.into(),
                    });
                }
                return Err(BodyError::Silent);
            }
            let outcome = self.split();
            self.partial_since = if self.splitter.pending().is_empty() {
                None
            } else {
                self.partial_since.or_else(|| Some(Instant::now()))
            };
            match outcome {
                Ok(true) => {
                    self.silent_since = Some(Instant::now());
                    return Ok(self.sensors);
                }
                Ok(false) => {}
                Err(problem) => {
                    self.silent_since = Some(Instant::now());
                    return Err(BodyError::Unreadable(problem));
                }
            }
        }
    }
}

fn io_error(source: std::io::Error) -> BodyError {
    BodyError::Io(source)
}

fn eof() -> BodyError {
    BodyError::Io(ErrorKind::UnexpectedEof.into())
}

impl Body for LolaBody {
    fn read(&mut self) -> Result<BodySensors, BodyError> {
        self.connect()?;
        match self.read_frame() {
            Err(error @ (BodyError::Io(_) | BodyError::Socket { .. })) => {
                let error = match error {
                    BodyError::Io(source) => self.socket_error(source),
                    other => other,
                };
                Err(self.disconnect(error))
            }
            other => other,
        }
    }

    fn write(&mut self, actuation: &Actuation, leds: &Leds) -> Result<(), BodyError> {
        let message = ActuatorMessage {
            leds: Some(*leds),
            // Reference clients keep both sonars on; LoLA reports their readings in every frame.
            sonar: Some([true, true]),
            ..ActuatorMessage::from(*actuation)
        };
        encode_actuator_message(&message, &mut self.output);
        let Some(stream) = self.stream.as_mut() else {
            return Err(BodyError::NotConnected("no LoLA socket"));
        };
        if let Err(source) = stream.write_all(&self.output) {
            let error = self.socket_error(source);
            return Err(self.disconnect(error));
        }
        Ok(())
    }

    fn pacing(&self) -> Pacing {
        Pacing::SelfPaced
    }

    fn name(&self) -> &'static str {
        "lola"
    }

    fn identity(&self) -> Option<protocol::RobotIdentity> {
        self.robot_config().map(|config| protocol::RobotIdentity {
            kind: protocol::BodyKind::Nao,
            config: config.clone(),
        })
    }

    fn missed_cycles(&self) -> u64 {
        self.skipped
    }

    fn take_connection_news(&mut self) -> bool {
        std::mem::take(&mut self.connected_news)
    }

    fn lola_counters(&self) -> Option<LolaCounters> {
        Some(self.counters)
    }
}
