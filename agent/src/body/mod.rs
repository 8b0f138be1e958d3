//! The `Body` trait and its implementations: the real robot through LoLA ([`lola::LolaBody`]), the
//! rigid-body simulator (`sim::SimBody`, with the `sim` feature) and a physics-free stand-in for tests ([`stand_in::StandInBody`]).
//!
//! A body is read once per cycle and written once per cycle. Bodies that keep their own time (LoLA writes
//! a frame every 12 ms) block in [`Body::read`]; bodies that do not (the stand-in, the simulator) are paced
//! by the agent's body loop, which [`Body::pacing`] tells it to do.

pub mod lola;
#[cfg(feature = "sim")]
pub mod sim;
pub mod stand_in;

use std::time::Duration;

use protocol::lola::Leds;
use protocol::{Actuation, BodySensors};

/// Who keeps the cycle's time.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Pacing {
    /// [`Body::read`] blocks until the body's next cycle (LoLA).
    SelfPaced,
    /// The body answers at once; the loop must wait this long between cycles.
    Clocked(Duration),
}

/// What went wrong with a body. Bodies recover by themselves where they can (LoLA reconnects); the loop
/// reports the error as an event, keeps running the executor (and with it the watchdog) and keeps cycling.
#[derive(Debug, thiserror::Error)]
pub enum BodyError {
    /// The LoLA socket could not be reached or broke.
    #[error("LoLA socket {path}: {source}")]
    Socket {
        /// The socket path.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A socket operation failed (named with the path by the body before it leaves it).
    #[error("LoLA socket: {0}")]
    Io(std::io::Error),
    /// A frame arrived but could not be read. The body loop answers it with the last good sensors.
    #[error("unreadable LoLA frame: {0}")]
    Unreadable(Unreadable),
    /// Nothing arrived for a cycle: the loop runs the executor for its watchdog and writes nothing.
    #[error("no LoLA frame for a cycle")]
    Silent,
    /// No sensors this cycle (not connected yet, or reconnecting).
    #[error("no sensor message: {0}")]
    NotConnected(&'static str),
    /// The simulator failed.
    #[error("simulator: {0}")]
    Simulator(String),
}

/// Why a frame could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Unreadable {
    /// It was cut as a message but did not decode.
    #[error("{0}")]
    Decode(#[from] protocol::lola::LolaError),
    /// Bytes that cannot start a sensor message.
    #[error("{bytes} bytes that do not start a sensor message were skipped")]
    Garbage {
        /// How many.
        bytes: usize,
    },
    /// The start of a frame whose rest never came.
    #[error("a frame was cut short after {bytes} bytes")]
    CutShort {
        /// How many arrived.
        bytes: usize,
    },
}

/// The identity of a body that is not a NAO: a body ID that says so, and this build's version.
pub fn made_up_identity(kind: protocol::BodyKind, body_id: &str) -> protocol::RobotIdentity {
    protocol::RobotIdentity {
        kind,
        config: protocol::RobotConfig {
            body_id: body_id.to_owned(),
            body_version: env!("CARGO_PKG_VERSION").to_owned(),
            head_id: body_id.to_owned(),
            head_version: env!("CARGO_PKG_VERSION").to_owned(),
        },
    }
}

/// A robot body, read and written once per cycle.
pub trait Body: Send {
    /// The sensors of the next cycle.
    fn read(&mut self) -> Result<BodySensors, BodyError>;
    /// The actuation for this cycle, with the status LEDs (bodies without LEDs ignore them).
    fn write(&mut self, actuation: &Actuation, leds: &Leds) -> Result<(), BodyError>;
    /// Who keeps the time.
    fn pacing(&self) -> Pacing;
    /// A short name for logs.
    fn name(&self) -> &'static str;
    /// Cycles the body had to drop because the agent answered too late (LoLA frames drained unread).
    fn missed_cycles(&self) -> u64 {
        0
    }
    /// Which robot this is, once the body knows (LoLA says so in its first message).
    fn identity(&self) -> Option<protocol::RobotIdentity>;
    /// Whether the body (re)connected since the last call: the robot may have been limp meanwhile, so the
    /// executor ramps from the measured pose.
    fn take_connection_news(&mut self) -> bool {
        false
    }
    /// The LoLA stream's counters (only the LoLA body has them), for the status file and the summary.
    fn lola_counters(&self) -> Option<lola::LolaCounters> {
        None
    }
}
