//! The schema hash exchanged in the handshake: a digest of the JSON schemas of every wire message, so that
//! two builds whose messages differ in shape refuse to control each other even if nobody bumped the version.

use sha2::{Digest, Sha256};

use crate::messages::{AgentDatagram, AgentMessage, StationDatagram, StationMessage};

/// Hex SHA-256 of the JSON schemas of all wire messages.
pub fn schema_hash() -> String {
    let mut hasher = Sha256::new();
    for schema in [
        schemars::schema_for!(StationMessage),
        schemars::schema_for!(AgentMessage),
        schemars::schema_for!(StationDatagram),
        schemars::schema_for!(AgentDatagram),
    ] {
        hasher.update(schema.as_value().to_string().as_bytes());
    }
    hasher
        .finalize()
        .iter()
        .map(|byte| format!("{byte:02x}"))
        .collect()
}

#[cfg(test)]
mod tests {
    #[test]
    fn schema_hash_is_stable_within_a_build() {
        let hash = super::schema_hash();
        assert_eq!(hash.len(), 64);
        assert_eq!(hash, super::schema_hash());
    }
}
