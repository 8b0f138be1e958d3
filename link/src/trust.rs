//! The peers this side trusts: pinned fingerprints, stored one per line in
//! `<config dir>/trusted-<role>s.txt`. Text after the fingerprint is a free comment, and lines starting
//! with `#` and blank lines are comments too; every edit (pairing, revoking) keeps them and the order.
//!
//! [`TrustFile`] is the file as text, for edits; [`TrustStore`] is the live set the verifier consults at
//! every handshake. Replacing the set (a reload after the file changed, see [`TrustFileWatch`]) also
//! closes the open connections of peers that are no longer trusted: the server runs
//! [`TrustStore::close_when_revoked`] beside each connection.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::sync::{Arc, RwLock};
use std::time::SystemTime;

use tokio::sync::watch;

use crate::error::LinkError;
use crate::files::{self, Privacy};
use crate::fingerprint::Fingerprint;
use crate::identity::Role;

/// The QUIC application close code of a connection closed because its peer was revoked.
pub const REVOKED_CLOSE_CODE: u32 = 403;

/// The first line of a trust file the link creates.
const HEADER: &str = "# Pinned SHA-256 certificate fingerprints, one per line; text after one is a comment.";

/// A shared, thread-safe set of pinned fingerprints. Cloning shares the set, so pairing or revoking while
/// a server runs takes effect at the next handshake, and revoking closes the revoked peer's connection.
#[derive(Debug, Clone)]
pub struct TrustStore {
    pinned: Arc<RwLock<BTreeSet<Fingerprint>>>,
    /// Bumped at every change, so that connections can watch for their peer's revocation.
    changes: Arc<watch::Sender<u64>>,
}

impl Default for TrustStore {
    fn default() -> Self {
        TrustStore {
            pinned: Arc::default(),
            changes: Arc::new(watch::Sender::new(0)),
        }
    }
}

/// What a reload changed.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct TrustChange {
    /// Newly trusted.
    pub added: Vec<Fingerprint>,
    /// No longer trusted (their connections are closed).
    pub removed: Vec<Fingerprint>,
}

impl TrustChange {
    /// Whether nothing changed.
    pub fn is_empty(&self) -> bool {
        self.added.is_empty() && self.removed.is_empty()
    }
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
        Ok(TrustStore::with(TrustFile::open(directory, peer)?.fingerprints()))
    }

    /// Write the set to `directory`'s trust file, keeping the file's comments and order: fingerprints no
    /// longer in the set lose their lines, new ones are appended.
    pub fn save(&self, directory: &Path, peer: Role) -> Result<(), LinkError> {
        let mut file = TrustFile::open(directory, peer)?;
        let wanted = self.fingerprints();
        for present in file.fingerprints() {
            if !wanted.contains(&present) {
                file.remove(present);
            }
        }
        for fingerprint in wanted {
            file.add(fingerprint);
        }
        file.save()
    }

    /// Reread `directory`'s trust file and trust exactly what it lists. On an error (a bad line, a file
    /// open to other users) the set is left as it was and the error returned.
    pub fn reload(&self, directory: &Path, peer: Role) -> Result<TrustChange, LinkError> {
        let file = TrustFile::open(directory, peer)?;
        Ok(self.replace(file.fingerprints()))
    }

    /// Trust exactly `fingerprints`; peers dropped from the set have their connections closed.
    pub fn replace(&self, fingerprints: impl IntoIterator<Item = Fingerprint>) -> TrustChange {
        let new: BTreeSet<Fingerprint> = fingerprints.into_iter().collect();
        let change = {
            let Ok(mut pinned) = self.pinned.write() else {
                return TrustChange::default();
            };
            let change = TrustChange {
                added: new.difference(&pinned).copied().collect(),
                removed: pinned.difference(&new).copied().collect(),
            };
            *pinned = new;
            change
        };
        if !change.is_empty() {
            self.changed();
        }
        change
    }

    /// Trust `fingerprint`.
    pub fn add(&self, fingerprint: Fingerprint) {
        let added = self
            .pinned
            .write()
            .is_ok_and(|mut pinned| pinned.insert(fingerprint));
        if added {
            self.changed();
        }
    }

    /// Stop trusting `fingerprint` (its open connection is closed); whether it was trusted.
    pub fn remove(&self, fingerprint: &Fingerprint) -> bool {
        let removed = self
            .pinned
            .write()
            .is_ok_and(|mut pinned| pinned.remove(fingerprint));
        if removed {
            self.changed();
        }
        removed
    }

    fn changed(&self) {
        self.changes.send_modify(|generation| *generation += 1);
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

    /// Resolves as soon as `peer` is no longer trusted (at once if it is not now).
    pub async fn revoked(&self, peer: Fingerprint) {
        // Subscribe before looking, so that a change between the look and the wait is not missed.
        let mut changes = self.changes.subscribe();
        while self.contains(&peer) {
            // The sender lives as long as `self`, so this cannot fail while we wait.
            if changes.changed().await.is_err() {
                std::future::pending::<()>().await;
            }
        }
    }

    /// Close `connection` with [`REVOKED_CLOSE_CODE`] as soon as its `peer` is no longer trusted; returns
    /// when either happens. The server spawns this beside every authenticated connection.
    pub async fn close_when_revoked(self, connection: quinn::Connection, peer: Fingerprint) {
        tokio::select! {
            () = self.revoked(peer) => {
                connection.close(REVOKED_CLOSE_CODE.into(), b"this key is no longer trusted by the peer");
            }
            _ = connection.closed() => {}
        }
    }
}

/// One line of a trust file: a fingerprint (with whatever followed it), or anything else, kept verbatim.
#[derive(Debug, Clone)]
struct Line {
    text: String,
    fingerprint: Option<Fingerprint>,
}

/// A trust file as text, for editing without losing its comments, blank lines and order.
#[derive(Debug, Clone)]
pub struct TrustFile {
    path: PathBuf,
    lines: Vec<Line>,
}

impl TrustFile {
    /// Read `directory`'s trust file for `peer`s (creating the directory 0700 if needed); an absent file
    /// is an empty list. A line that is neither a comment nor a fingerprint is refused with its number.
    pub fn open(directory: &Path, peer: Role) -> Result<Self, LinkError> {
        files::private_directory(directory)?;
        let path = TrustStore::path(directory, peer);
        let Some(bytes) = files::read_checked(&path, Privacy::Secret)? else {
            return Ok(TrustFile {
                path,
                lines: vec![Line {
                    text: HEADER.to_owned(),
                    fingerprint: None,
                }],
            });
        };
        let text = String::from_utf8(bytes).map_err(|_| LinkError::BadKeyFile {
            path: path.clone(),
            reason: "not UTF-8 text".into(),
        })?;
        let mut lines = Vec::new();
        for (number, text) in text.lines().enumerate() {
            let fingerprint = match text.split_whitespace().next() {
                None => None,
                Some(word) if word.starts_with('#') => None,
                Some(word) => Some(word.parse().map_err(|_| LinkError::BadKeyFile {
                    path: path.clone(),
                    reason: format!("line {}: {word:?} is not a fingerprint", number + 1),
                })?),
            };
            lines.push(Line {
                text: text.to_owned(),
                fingerprint,
            });
        }
        Ok(TrustFile { path, lines })
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The fingerprints listed, in file order, each once.
    pub fn fingerprints(&self) -> Vec<Fingerprint> {
        let mut seen = BTreeSet::new();
        self.lines
            .iter()
            .filter_map(|line| line.fingerprint)
            .filter(|fingerprint| seen.insert(*fingerprint))
            .collect()
    }

    /// Whether `fingerprint` is listed.
    pub fn contains(&self, fingerprint: Fingerprint) -> bool {
        self.lines
            .iter()
            .any(|line| line.fingerprint == Some(fingerprint))
    }

    /// List `fingerprint` at the end, unless it is listed already; whether it was added.
    pub fn add(&mut self, fingerprint: Fingerprint) -> bool {
        if self.contains(fingerprint) {
            return false;
        }
        self.lines.push(Line {
            text: fingerprint.to_string(),
            fingerprint: Some(fingerprint),
        });
        true
    }

    /// Remove every line listing `fingerprint` (other lines stay as they are); whether there was one.
    pub fn remove(&mut self, fingerprint: Fingerprint) -> bool {
        let before = self.lines.len();
        self.lines.retain(|line| line.fingerprint != Some(fingerprint));
        self.lines.len() != before
    }

    /// Write the file back (mode 0600, atomically).
    pub fn save(&self) -> Result<(), LinkError> {
        let mut text = String::new();
        for line in &self.lines {
            text.push_str(&line.text);
            text.push('\n');
        }
        files::write_private(&self.path, text.as_bytes())
    }
}

/// What identifies one version of a file without reading it: a rename gives a new inode, a write a new
/// modification time or size.
#[derive(Debug, Clone, PartialEq, Eq)]
struct Stamp {
    inode: u64,
    size: u64,
    modified: Option<SystemTime>,
    changed: (i64, i64),
}

impl Stamp {
    fn of(path: &Path) -> Option<Stamp> {
        use std::os::unix::fs::MetadataExt;
        // The link itself if it is one: reading it will refuse it, and a changed target is no change.
        let metadata = std::fs::symlink_metadata(path).ok()?;
        Some(Stamp {
            inode: metadata.ino(),
            size: metadata.len(),
            modified: metadata.modified().ok(),
            changed: (metadata.ctime(), metadata.ctime_nsec()),
        })
    }
}

/// Follows a trust file so that a running side trusts what the file says: [`TrustFileWatch::poll`]
/// (about once a second) reloads when the file's metadata changed, [`TrustFileWatch::reload`] (on
/// SIGHUP) at once.
#[derive(Debug)]
pub struct TrustFileWatch {
    directory: PathBuf,
    peer: Role,
    store: TrustStore,
    seen: Option<Stamp>,
}

impl TrustFileWatch {
    /// Watch `directory`'s trust file for `peer`s, applying it to `store`, which is taken to be loaded
    /// from the file as it is now.
    pub fn new(directory: &Path, peer: Role, store: TrustStore) -> Self {
        TrustFileWatch {
            seen: Stamp::of(&TrustStore::path(directory, peer)),
            directory: directory.to_owned(),
            peer,
            store,
        }
    }

    /// The file watched.
    pub fn path(&self) -> PathBuf {
        TrustStore::path(&self.directory, self.peer)
    }

    /// Reload if the file changed since it was last seen: `None` if it did not.
    pub fn poll(&mut self) -> Option<Result<TrustChange, LinkError>> {
        let now = Stamp::of(&self.path());
        if now == self.seen {
            return None;
        }
        Some(self.reload())
    }

    /// Reload now. A refused file leaves the trusted set as it was.
    pub fn reload(&mut self) -> Result<TrustChange, LinkError> {
        self.seen = Stamp::of(&self.path());
        self.store.reload(&self.directory, self.peer)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let directory = std::env::temp_dir().join(format!("link-trust-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&directory);
        directory
    }

    #[test]
    fn the_trust_list_round_trips_and_bad_lines_are_named() {
        let directory = scratch("round-trip");
        let store = TrustStore::load(&directory, Role::Agent).expect("absent is empty");
        assert!(store.fingerprints().is_empty());
        let fingerprint = Fingerprint::of_certificate(b"agent");
        store.add(fingerprint);
        store.save(&directory, Role::Agent).expect("saves");
        let loaded = TrustStore::load(&directory, Role::Agent).expect("loads");
        assert!(loaded.contains(&fingerprint));
        files::write_private(&TrustStore::path(&directory, Role::Agent), b"nonsense\n").expect("writes");
        let error = TrustStore::load(&directory, Role::Agent).expect_err("bad line");
        assert!(error.to_string().contains("line 1"), "{error}");
        let _ = std::fs::remove_dir_all(&directory);
    }

    #[test]
    fn edits_keep_comments_blank_lines_and_order() {
        let directory = scratch("comments");
        let [first, second, third] =
            [&b"one"[..], &b"two"[..], &b"three"[..]].map(Fingerprint::of_certificate);
        let original =
            format!("# the lab's stations\n\n{second}  # bench PC\n# retired soon:\n{first} laptop\n");
        files::private_directory(&directory).expect("directory");
        files::write_private(&TrustStore::path(&directory, Role::Station), original.as_bytes())
            .expect("writes");
        let mut file = TrustFile::open(&directory, Role::Station).expect("opens");
        assert_eq!(file.fingerprints(), vec![second, first]);
        assert!(file.add(third));
        assert!(!file.add(second), "already listed");
        assert!(file.remove(first));
        assert!(!file.remove(first), "already gone");
        file.save().expect("saves");
        let text = std::fs::read_to_string(file.path()).expect("reads");
        assert_eq!(
            text,
            format!("# the lab's stations\n\n{second}  # bench PC\n# retired soon:\n{third}\n")
        );
        // The store's save keeps them too.
        let store = TrustStore::load(&directory, Role::Station).expect("loads");
        store.add(first);
        store.save(&directory, Role::Station).expect("saves");
        let text = std::fs::read_to_string(file.path()).expect("reads");
        assert!(text.starts_with("# the lab's stations\n\n"), "{text}");
        assert!(text.contains(&format!("{second}  # bench PC\n")), "{text}");
        let _ = std::fs::remove_dir_all(&directory);
    }

    #[test]
    fn a_watch_reloads_on_change_and_keeps_the_set_on_a_bad_file() {
        let directory = scratch("watch");
        let [first, second] = [&b"one"[..], &b"two"[..]].map(Fingerprint::of_certificate);
        let mut file = TrustFile::open(&directory, Role::Station).expect("opens");
        file.add(first);
        file.add(second);
        file.save().expect("saves");
        let store = TrustStore::load(&directory, Role::Station).expect("loads");
        let mut watch = TrustFileWatch::new(&directory, Role::Station, store.clone());
        assert!(watch.poll().is_none(), "nothing changed");
        file.remove(first);
        file.save().expect("saves");
        let change = watch.poll().expect("changed").expect("reloads");
        assert_eq!(change.removed, vec![first]);
        assert!(!store.contains(&first) && store.contains(&second));
        assert!(watch.poll().is_none(), "seen");
        files::write_private(&watch.path(), b"garbage\n").expect("writes");
        assert!(watch.poll().expect("changed").is_err());
        assert!(store.contains(&second), "a bad file leaves the set as it was");
        let _ = std::fs::remove_dir_all(&directory);
    }

    #[test]
    fn a_revoked_peer_is_noticed_by_its_watcher() {
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .expect("runtime");
        let peer = Fingerprint::of_certificate(b"station");
        let other = Fingerprint::of_certificate(b"other");
        let store = TrustStore::with([peer, other]);
        runtime.block_on(async {
            let waiting = tokio::spawn({
                let store = store.clone();
                async move { store.revoked(peer).await }
            });
            tokio::task::yield_now().await;
            store.replace([peer]);
            tokio::task::yield_now().await;
            assert!(!waiting.is_finished(), "an unrelated change is not a revocation");
            store.replace([other]);
            tokio::time::timeout(std::time::Duration::from_secs(5), waiting)
                .await
                .expect("noticed")
                .expect("joins");
        });
    }
}
