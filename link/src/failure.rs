//! Why the station is not connected, in the operator's terms. QUIC reports every failure as a connection
//! error; the few an operator can act on differ in who refused whom: the robot refusing this station's
//! certificate (pair it), this station refusing the robot's (a reinstalled robot, or the wrong address),
//! no answer at all (wrong address, robot off, network), or the agent closing on purpose (it stopped, or
//! another connection of this station replaced this one).

use std::net::SocketAddr;

/// TLS alerts are carried as QUIC error codes 0x100 + alert (RFC 9001, 4.8).
const CRYPTO_ERROR_BASE: u64 = 0x100;
/// The close reason the agent sends when it stops (see `AgentListener::close`).
pub const AGENT_STOPPING: &[u8] = b"agent stopping";

/// What went wrong with the last connection attempt.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LinkFailure {
    /// The robot refused this station's certificate: it has not paired with this station.
    NotTrusted {
        /// This station's fingerprint, which the robot must be told.
        station: String,
    },
    /// This station refused the robot's certificate: it is not the robot this station paired with.
    UnknownRobotKey,
    /// Nothing answered within the handshake's time.
    Unreachable,
    /// The agent closed the connection because it is stopping (its robot sits down and relaxes).
    AgentStopped,
    /// The agent closed the connection with this reason (for example a newer connection replaced it).
    ClosedByAgent(String),
    /// The connection broke after it had worked (idle timeout, reset).
    Lost(String),
    /// Anything else, as QUIC or the handshake described it.
    Other(String),
}

impl LinkFailure {
    /// Classify a QUIC connection error. `station` is this station's fingerprint, hex.
    pub fn of(error: &quinn::ConnectionError, station: &str, established: bool) -> LinkFailure {
        use quinn::ConnectionError as E;
        match error {
            // Our verifier refused the robot's certificate: a TLS alert raised here.
            E::TransportError(transport) if is_crypto(transport.code) => LinkFailure::UnknownRobotKey,
            // The robot's TLS stack refused ours: a TLS alert from the peer.
            E::ConnectionClosed(close) if is_crypto(close.error_code) => LinkFailure::NotTrusted {
                station: station.to_owned(),
            },
            E::ApplicationClosed(close) if close.reason.as_ref() == AGENT_STOPPING => {
                LinkFailure::AgentStopped
            }
            E::ApplicationClosed(close) => {
                LinkFailure::ClosedByAgent(String::from_utf8_lossy(&close.reason).into_owned())
            }
            E::TimedOut if !established => LinkFailure::Unreachable,
            E::TimedOut | E::Reset => LinkFailure::Lost(error.to_string()),
            other => LinkFailure::Other(other.to_string()),
        }
    }

    /// Whether retrying soon can help: a refusal needs a person to pair first, so it is retried only at
    /// the slowest pace.
    pub fn needs_an_operator(&self) -> bool {
        matches!(
            self,
            LinkFailure::NotTrusted { .. } | LinkFailure::UnknownRobotKey
        )
    }

    /// The sentence the operator reads, with the robot's address.
    pub fn describe(&self, agent: SocketAddr) -> String {
        match self {
            LinkFailure::NotTrusted { station } => format!(
                "the robot at {agent} does not trust this station (fingerprint {station}): pair it \
                 (start the agent with `--trust {station}`)"
            ),
            LinkFailure::UnknownRobotKey => format!(
                "the robot at {agent} presents a key this station has not paired with: check the address, \
                 or pair again if the robot was reinstalled (`station pair`)"
            ),
            LinkFailure::Unreachable => format!(
                "the robot at {agent} is unreachable: no answer (is the agent running, is the address right?)"
            ),
            LinkFailure::AgentStopped => {
                format!("the agent at {agent} stopped: its robot sits down and relaxes")
            }
            LinkFailure::ClosedByAgent(reason) => format!("the agent at {agent} closed the link: {reason}"),
            LinkFailure::Lost(reason) => format!("the link to {agent} was lost: {reason}"),
            LinkFailure::Other(reason) => format!("connecting to {agent}: {reason}"),
        }
    }
}

fn is_crypto(code: quinn::TransportErrorCode) -> bool {
    let code = u64::from(code);
    (CRYPTO_ERROR_BASE..CRYPTO_ERROR_BASE + 0x100).contains(&code)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn address() -> SocketAddr {
        "192.0.2.7:4433".parse().expect("address")
    }

    #[test]
    fn refusals_are_told_apart_from_silence() {
        let peer_alert = quinn::ConnectionError::ConnectionClosed(quinn::ConnectionClose {
            error_code: quinn::TransportErrorCode::crypto(48),
            frame_type: None,
            reason: b"unknown ca".to_vec().into(),
        });
        let failure = LinkFailure::of(&peer_alert, "ab12", true);
        assert_eq!(
            failure,
            LinkFailure::NotTrusted {
                station: "ab12".into()
            }
        );
        assert!(
            failure
                .describe(address())
                .contains("does not trust this station (fingerprint ab12)")
        );
        assert!(failure.needs_an_operator());

        let timed_out = LinkFailure::of(&quinn::ConnectionError::TimedOut, "ab12", false);
        assert_eq!(timed_out, LinkFailure::Unreachable);
        assert!(
            timed_out
                .describe(address())
                .contains("192.0.2.7:4433 is unreachable")
        );
        assert!(!timed_out.needs_an_operator());
        assert!(matches!(
            LinkFailure::of(&quinn::ConnectionError::TimedOut, "ab12", true),
            LinkFailure::Lost(_)
        ));

        let stopping = quinn::ConnectionError::ApplicationClosed(quinn::ApplicationClose {
            error_code: 0u32.into(),
            reason: AGENT_STOPPING.to_vec().into(),
        });
        assert_eq!(
            LinkFailure::of(&stopping, "ab12", true),
            LinkFailure::AgentStopped
        );
    }
}
