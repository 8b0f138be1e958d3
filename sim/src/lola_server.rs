//! A LoLA-compatible Unix stream socket served by the simulator, so `agent --body lola` runs against it
//! unchanged.
//!
//! Every 12 ms of wall-clock time the simulator steps once and writes one 896-byte sensor message;
//! actuator messages (any subset of keys) are read without blocking, split at MessagePack value
//! boundaries and merged into the command for the next cycle. Like LoLA, it serves one client at a
//! time, keeps the robot running between clients, and drops frames a slow client does not read rather
//! than queueing them. Malformed messages are counted and skipped, never fatal.

use std::io::{ErrorKind, Read, Write};
use std::os::unix::net::{UnixListener, UnixStream};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use protocol::Actuation;
use protocol::lola::{self, SENSOR_MESSAGE_SIZE};
use thiserror::Error;

use crate::config::CYCLE;
use crate::simulation::{Simulation, robot_config};

/// Most unsent sensor bytes kept for a slow client before frames are dropped (four messages).
const MAX_PENDING_OUTPUT: usize = 4 * SENSOR_MESSAGE_SIZE;
/// Most buffered input bytes without a complete message before the buffer is discarded.
const MAX_PENDING_INPUT: usize = 64 * 1024;

/// Why the server stopped.
#[derive(Debug, Error)]
pub enum ServerError {
    /// The socket could not be created.
    #[error("cannot listen on LoLA socket {path}: {source}")]
    Bind {
        /// The socket path.
        path: PathBuf,
        /// The system error.
        source: std::io::Error,
    },
    /// The listening socket failed.
    #[error("LoLA socket {path} failed: {source}")]
    Socket {
        /// The socket path.
        path: PathBuf,
        /// The system error.
        source: std::io::Error,
    },
}

/// Counters of one serving run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct ServerStatistics {
    /// Cycles simulated.
    pub cycles: u64,
    /// Sensor messages written.
    pub frames_sent: u64,
    /// Sensor messages dropped because the client did not read.
    pub frames_dropped: u64,
    /// Actuator messages applied.
    pub messages_received: u64,
    /// Actuator messages that did not decode.
    pub messages_malformed: u64,
    /// Clients that connected.
    pub clients: u64,
}

struct Client {
    stream: UnixStream,
    input: Vec<u8>,
    output: Vec<u8>,
}

/// Merge the keys of one actuator message into the running command.
fn merge(command: &mut Actuation, message: &lola::ActuatorMessage) {
    if let Some(position) = message.position {
        command.position = position;
    }
    if let Some(stiffness) = message.stiffness {
        command.stiffness = stiffness;
    }
}

impl Client {
    /// Read what is available and apply every complete message; `false` when the client is gone.
    fn receive(&mut self, command: &mut Actuation, statistics: &mut ServerStatistics) -> bool {
        let mut chunk = [0u8; 4096];
        loop {
            match self.stream.read(&mut chunk) {
                Ok(0) => return false,
                Ok(count) => self.input.extend_from_slice(&chunk[..count]),
                Err(error) if error.kind() == ErrorKind::WouldBlock => break,
                Err(error) if error.kind() == ErrorKind::Interrupted => continue,
                Err(_) => return false,
            }
        }
        loop {
            match lola::complete_message_length(&self.input) {
                Ok(Some(length)) => {
                    match lola::decode_actuator_message(&self.input[..length]) {
                        Ok(message) if message.check_finite().is_ok() => {
                            merge(command, &message);
                            statistics.messages_received += 1;
                        }
                        _ => statistics.messages_malformed += 1,
                    }
                    self.input.drain(..length);
                }
                Ok(None) => break,
                Err(_) => {
                    // A byte that cannot start a MessagePack value: skip it and resynchronise on the next.
                    statistics.messages_malformed += 1;
                    self.input.drain(..1);
                }
            }
        }
        if self.input.len() > MAX_PENDING_INPUT {
            statistics.messages_malformed += 1;
            self.input.clear();
        }
        true
    }

    /// Queue one frame (or drop it if the client is behind) and write what the socket takes.
    fn send(&mut self, frame: &[u8], statistics: &mut ServerStatistics) -> bool {
        if self.output.len() + frame.len() <= MAX_PENDING_OUTPUT {
            self.output.extend_from_slice(frame);
            statistics.frames_sent += 1;
        } else {
            statistics.frames_dropped += 1;
        }
        while !self.output.is_empty() {
            match self.stream.write(&self.output) {
                Ok(0) => return false,
                Ok(count) => {
                    self.output.drain(..count);
                }
                Err(error) if error.kind() == ErrorKind::WouldBlock => break,
                Err(error) if error.kind() == ErrorKind::Interrupted => continue,
                Err(_) => return false,
            }
        }
        true
    }
}

/// Serve `simulation` on a Unix stream socket at `path` in real time, for `duration` (forever if
/// `None`). A stale socket file at `path` is replaced.
pub fn serve(
    simulation: &mut Simulation,
    path: &Path,
    duration: Option<Duration>,
) -> Result<ServerStatistics, ServerError> {
    if path.exists() {
        // A socket left by an earlier run would make bind fail; the path is ours to serve.
        let _ = std::fs::remove_file(path);
    }
    let listener = UnixListener::bind(path).map_err(|source| ServerError::Bind {
        path: path.to_owned(),
        source,
    })?;
    listener
        .set_nonblocking(true)
        .map_err(|source| ServerError::Socket {
            path: path.to_owned(),
            source,
        })?;
    let config = robot_config();
    let mut statistics = ServerStatistics::default();
    let mut command = crate::simulation::stand_actuation();
    let mut client: Option<Client> = None;
    let start = Instant::now();
    let mut deadline = start;
    loop {
        if duration.is_some_and(|limit| start.elapsed() >= limit) {
            break;
        }
        if client.is_none() {
            match listener.accept() {
                Ok((stream, _)) => {
                    if stream.set_nonblocking(true).is_ok() {
                        statistics.clients += 1;
                        client = Some(Client {
                            stream,
                            input: Vec::with_capacity(4096),
                            output: Vec::with_capacity(MAX_PENDING_OUTPUT),
                        });
                    }
                }
                Err(error) if error.kind() == ErrorKind::WouldBlock => {}
                Err(source) => {
                    return Err(ServerError::Socket {
                        path: path.to_owned(),
                        source,
                    });
                }
            }
        }
        if let Some(connected) = client.as_mut()
            && !connected.receive(&mut command, &mut statistics)
        {
            client = None;
        }
        let sensors = simulation.step(&command);
        statistics.cycles += 1;
        if let Some(connected) = client.as_mut() {
            match lola::encode_sensor_message(&sensors, &config) {
                Ok(frame) => {
                    if !connected.send(&frame, &mut statistics) {
                        client = None;
                    }
                }
                Err(_) => statistics.frames_dropped += 1,
            }
        }
        deadline += CYCLE;
        let now = Instant::now();
        if deadline > now {
            std::thread::sleep(deadline - now);
        } else if now - deadline > CYCLE * 10 {
            // Far behind (a suspended process): skip ahead rather than burst.
            deadline = now;
        }
    }
    let _ = std::fs::remove_file(path);
    Ok(statistics)
}
