//! The peers this side trusts: a list of pinned fingerprints, stored one per line in
//! `<config dir>/trusted-<role>s.txt` (text after the fingerprint is a free comment).

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::{Arc, RwLock};

use crate::error::LinkError;
use crate::fingerprint::Fingerprint;
use crate::identity::Role;
use crate::storage::write_atomically;

/// A shared, thread-safe set of pinned fingerprints. Cloning shares the set, so pairing while a server
/// runs takes effect at the next handshake.
#[derive(Debug, Clone, Default)]
pub struct TrustStore {
    pinned: Arc<RwLock<BTreeSet<Fingerprint>>>,
}

impl TrustStore {
    /// A store that trusts exactly `fingerprints` (in memory only).
    pub fn with(fingerprints: impl IntoIterator<Item = Fingerprint>) -> Self {
        let store = TrustStore::default();
        for fingerprint in fingerprints {
            store.add(fingerprint);
        }
        store
    }

    /// Where the fingerprints of trusted `peer`s are kept in `directory`.
    pub fn path(directory: &Path, peer: Role) -> PathBuf {
        let name = match peer {
            Role::Agent => "trusted-agents.txt",
            Role::Station => "trusted-stations.txt",
        };
        directory.join(name)
    }

    /// Load the trusted `peer`s from `directory` (an absent file is an empty list).
    pub fn load(directory: &Path, peer: Role) -> Result<Self, LinkError> {
        let path = Self::path(directory, peer);
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(error) if error.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(source) => {
                return Err(LinkError::File {
                    operation: "reading",
                    path,
                    source,
                });
            }
        };
        let store = TrustStore::default();
        for (number, line) in text.lines().enumerate() {
            let Some(word) = line.split_whitespace().next() else {
                continue;
            };
            if word.starts_with('#') {
                continue;
            }
            let fingerprint = word.parse().map_err(|_| LinkError::BadKeyFile {
                path: path.clone(),
                reason: format!("line {}: {word:?} is not a fingerprint", number + 1),
            })?;
            store.add(fingerprint);
        }
        Ok(store)
    }

    /// Write the list to `directory` atomically.
    pub fn save(&self, directory: &Path, peer: Role) -> Result<(), LinkError> {
        std::fs::create_dir_all(directory).map_err(|source| LinkError::File {
            operation: "creating config directory",
            path: directory.to_owned(),
            source,
        })?;
        let mut text = String::from("# Pinned SHA-256 certificate fingerprints, one per line.\n");
        for fingerprint in self.fingerprints() {
            text.push_str(&format!("{fingerprint}\n"));
        }
        write_atomically(&Self::path(directory, peer), text.as_bytes(), false)
    }

    /// Trust `fingerprint`.
    pub fn add(&self, fingerprint: Fingerprint) {
        if let Ok(mut pinned) = self.pinned.write() {
            pinned.insert(fingerprint);
        }
    }

    /// Whether `fingerprint` is trusted.
    pub fn contains(&self, fingerprint: &Fingerprint) -> bool {
        self.pinned
            .read()
            .is_ok_and(|pinned| pinned.contains(fingerprint))
    }

    /// Every trusted fingerprint, sorted.
    pub fn fingerprints(&self) -> Vec<Fingerprint> {
        self.pinned
            .read()
            .map(|pinned| pinned.iter().copied().collect())
            .unwrap_or_default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_trust_list_round_trips_and_bad_lines_are_named() {
        let directory = std::env::temp_dir().join(format!("link-trust-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&directory);
        let store = TrustStore::load(&directory, Role::Agent).expect("absent is empty");
        assert!(store.fingerprints().is_empty());
        let fingerprint = Fingerprint::of_certificate(b"agent");
        store.add(fingerprint);
        store.save(&directory, Role::Agent).expect("saves");
        let loaded = TrustStore::load(&directory, Role::Agent).expect("loads");
        assert!(loaded.contains(&fingerprint));
        std::fs::write(TrustStore::path(&directory, Role::Agent), "nonsense\n").expect("writes");
        let error = TrustStore::load(&directory, Role::Agent).expect_err("bad line");
        assert!(error.to_string().contains("line 1"), "{error}");
        let _ = std::fs::remove_dir_all(&directory);
    }
}
