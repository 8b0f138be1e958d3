//! The real robot's body: the LoLA Unix stream socket (normally `/tmp/robocup`).
//!
//! Each cycle LoLA writes one 896-byte sensor message and expects one actuator message back. This body
//! reads exactly whole messages, drains the socket so the freshest message is the one answered (older ones
//! are counted as missed cycles), reconnects when the socket goes away, and never stops reading: a client
//! that stops reading is ignored by LoLA until it reconnects.

use std::io::{ErrorKind, Read, Write};
use std::os::unix::net::UnixStream;
use std::path::PathBuf;
use std::time::Duration;

use protocol::lola::{ActuatorMessage, SENSOR_MESSAGE_SIZE, decode_sensor_message, encode_actuator_message};
use protocol::{Actuation, BodySensors, RobotConfig};

use super::{Body, BodyError, Pacing};

/// The socket LoLA serves on a NAO V6.
pub const DEFAULT_SOCKET: &str = "/tmp/robocup";

/// How long a read waits before the socket is declared silent and reconnected.
const READ_TIMEOUT: Duration = Duration::from_millis(500);

/// Pause between reconnection attempts, so a missing socket does not spin a core.
const RECONNECT_PAUSE: Duration = Duration::from_millis(100);

/// The LoLA body.
#[derive(Debug)]
pub struct LolaBody {
    path: PathBuf,
    stream: Option<UnixStream>,
    pending: Vec<u8>,
    chunk: Vec<u8>,
    output: Vec<u8>,
    skipped: u64,
    robot: Option<RobotConfig>,
}

impl LolaBody {
    /// A body on the socket at `path`; it connects on the first read.
    pub fn new(path: impl Into<PathBuf>) -> Self {
        LolaBody {
            path: path.into(),
            stream: None,
            pending: Vec::with_capacity(4 * SENSOR_MESSAGE_SIZE),
            chunk: vec![0; 4 * SENSOR_MESSAGE_SIZE],
            output: Vec::with_capacity(1024),
            skipped: 0,
            robot: None,
        }
    }

    /// The identification strings from the newest sensor message.
    pub fn robot_config(&self) -> Option<&RobotConfig> {
        self.robot.as_ref()
    }

    fn socket_error(&self, source: std::io::Error) -> BodyError {
        BodyError::Socket {
            path: self.path.display().to_string(),
            source,
        }
    }

    fn connect(&mut self) -> Result<&mut UnixStream, BodyError> {
        if self.stream.is_none() {
            let stream = UnixStream::connect(&self.path).map_err(|error| {
                std::thread::sleep(RECONNECT_PAUSE);
                self.socket_error(error)
            })?;
            stream
                .set_read_timeout(Some(READ_TIMEOUT))
                .map_err(|error| self.socket_error(error))?;
            self.pending.clear();
            self.stream = Some(stream);
        }
        self.stream
            .as_mut()
            .ok_or_else(|| BodyError::NotConnected("no LoLA socket".into()))
    }

    fn disconnect(&mut self, error: BodyError) -> BodyError {
        self.stream = None;
        self.pending.clear();
        error
    }

    fn fill(&mut self) -> Result<(), BodyError> {
        let path = self.path.display().to_string();
        let Some(stream) = self.stream.as_mut() else {
            return Err(BodyError::NotConnected("no LoLA socket".into()));
        };
        // Block until one whole message is there.
        while self.pending.len() < SENSOR_MESSAGE_SIZE {
            match stream.read(&mut self.chunk) {
                Ok(0) => {
                    return Err(BodyError::Socket {
                        path,
                        source: ErrorKind::UnexpectedEof.into(),
                    });
                }
                Ok(count) => self.pending.extend_from_slice(&self.chunk[..count]),
                Err(error) if error.kind() == ErrorKind::Interrupted => {}
                Err(source) => return Err(BodyError::Socket { path, source }),
            }
        }
        // Drain whatever else is waiting, so the freshest message is answered.
        stream.set_nonblocking(true).map_err(|source| BodyError::Socket {
            path: path.clone(),
            source,
        })?;
        let drained = loop {
            match stream.read(&mut self.chunk) {
                Ok(0) => {
                    break Err(BodyError::Socket {
                        path: path.clone(),
                        source: ErrorKind::UnexpectedEof.into(),
                    });
                }
                Ok(count) => self.pending.extend_from_slice(&self.chunk[..count]),
                Err(error) if error.kind() == ErrorKind::WouldBlock => break Ok(()),
                Err(error) if error.kind() == ErrorKind::Interrupted => {}
                Err(source) => {
                    break Err(BodyError::Socket {
                        path: path.clone(),
                        source,
                    });
                }
            }
        };
        stream
            .set_nonblocking(false)
            .map_err(|source| BodyError::Socket { path, source })?;
        drained
    }
}

impl Body for LolaBody {
    fn read(&mut self) -> Result<BodySensors, BodyError> {
        self.connect()?;
        if let Err(error) = self.fill() {
            return Err(self.disconnect(error));
        }
        let complete = self.pending.len() / SENSOR_MESSAGE_SIZE;
        self.skipped += (complete as u64).saturating_sub(1);
        let start = (complete - 1) * SENSOR_MESSAGE_SIZE;
        let decoded = decode_sensor_message(&self.pending[start..start + SENSOR_MESSAGE_SIZE]);
        self.pending.drain(..complete * SENSOR_MESSAGE_SIZE);
        let (sensors, robot) = decoded?;
        self.robot = Some(robot);
        Ok(sensors)
    }

    fn write(&mut self, actuation: &Actuation) -> Result<(), BodyError> {
        self.output.clear();
        encode_actuator_message(&ActuatorMessage::from(*actuation), &mut self.output);
        let path = self.path.display().to_string();
        let Some(stream) = self.stream.as_mut() else {
            return Err(BodyError::NotConnected("no LoLA socket".into()));
        };
        if let Err(source) = stream.write_all(&self.output) {
            return Err(self.disconnect(BodyError::Socket { path, source }));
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
        self.robot.clone().map(|config| protocol::RobotIdentity {
            kind: protocol::BodyKind::Nao,
            config,
        })
    }

    fn missed_cycles(&self) -> u64 {
        self.skipped
    }
}
