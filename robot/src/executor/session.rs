//! The per-connection gate in front of the executor: no command before a matching `Hello`, and command
//! identifiers that strictly increase, so a replayed or reordered command is refused.

use protocol::{Hello, NackReason, PROTOCOL_VERSION, schema_hash};

/// How far the handshake has come on the current connection.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Handshake {
    /// No `Hello` yet: commands are refused.
    #[default]
    Pending,
    /// The peers agree: commands are accepted.
    Agreed,
    /// The peers disagree: telemetry only, with the reason.
    Mismatch(String),
}

/// The agent's own `Hello`.
pub fn agent_hello() -> Hello {
    Hello {
        protocol_version: PROTOCOL_VERSION,
        schema_hash: schema_hash(),
        software: format!("agent {}", env!("CARGO_PKG_VERSION")),
    }
}

/// Compare a peer's `Hello` with ours: `None` when they agree, else the reason, for the operator.
pub fn compare_hello(ours: &Hello, theirs: &Hello) -> Option<String> {
    if theirs.protocol_version != ours.protocol_version {
        return Some(format!(
            "protocol version {} against ours {}",
            theirs.protocol_version, ours.protocol_version
        ));
    }
    if theirs.schema_hash != ours.schema_hash {
        let short = |hash: &str| hash.chars().take(12).collect::<String>();
        return Some(format!(
            "schema hash {} against ours {}",
            short(&theirs.schema_hash),
            short(&ours.schema_hash)
        ));
    }
    None
}

/// The gate's state for one connection.
#[derive(Debug, Clone, Default)]
pub struct Session {
    handshake: Handshake,
    last_command: Option<u64>,
    refused: u64,
}

impl Session {
    /// The handshake state.
    pub fn handshake(&self) -> &Handshake {
        &self.handshake
    }

    /// Whether control is allowed on this connection.
    pub fn agreed(&self) -> bool {
        self.handshake == Handshake::Agreed
    }

    /// Commands refused by the gate (before the handshake, on a mismatch, or replayed).
    pub fn refused(&self) -> u64 {
        self.refused
    }

    /// Record the peer's `Hello`. A second `Hello` on the same connection cannot upgrade a mismatch.
    pub fn hello(&mut self, ours: &Hello, theirs: &Hello) {
        self.handshake = match (&self.handshake, compare_hello(ours, theirs)) {
            (Handshake::Mismatch(reason), _) => Handshake::Mismatch(reason.clone()),
            (_, Some(reason)) => Handshake::Mismatch(reason),
            (_, None) => Handshake::Agreed,
        };
    }

    /// Whether command `id` may pass; on success it becomes the last identifier seen.
    pub fn admit(&mut self, id: u64) -> Result<(), NackReason> {
        let verdict = match (&self.handshake, self.last_command) {
            (Handshake::Pending, _) => Err(NackReason::HandshakeRequired),
            (Handshake::Mismatch(_), _) => Err(NackReason::VersionMismatch),
            (Handshake::Agreed, Some(last)) if id <= last => Err(NackReason::StaleIdentifier { last }),
            (Handshake::Agreed, _) => Ok(()),
        };
        match verdict {
            Ok(()) => self.last_command = Some(id),
            Err(_) => self.refused += 1,
        }
        verdict
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_need_an_agreed_handshake_and_increasing_ids() {
        let ours = agent_hello();
        let mut session = Session::default();
        assert_eq!(session.admit(1), Err(NackReason::HandshakeRequired));
        session.hello(&ours, &ours);
        assert_eq!(session.admit(1), Ok(()));
        assert_eq!(session.admit(1), Err(NackReason::StaleIdentifier { last: 1 }));
        assert_eq!(session.admit(0), Err(NackReason::StaleIdentifier { last: 1 }));
        assert_eq!(session.admit(7), Ok(()));
        assert_eq!(session.refused(), 3);
    }

    #[test]
    fn a_mismatch_is_telemetry_only_and_sticks() {
        let ours = agent_hello();
        let mut theirs = ours.clone();
        theirs.schema_hash = "0".repeat(64);
        let mut session = Session::default();
        session.hello(&ours, &theirs);
        let Handshake::Mismatch(reason) = session.handshake().clone() else {
            panic!("agreed")
        };
        assert!(reason.contains("schema hash 000000000000"), "{reason}");
        session.hello(&ours, &ours);
        assert_eq!(session.admit(1), Err(NackReason::VersionMismatch));
    }
}
