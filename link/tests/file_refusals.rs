//! Key, certificate and trust files that are not safe to use are refused with the path named and without
//! blocking: a symbolic link (to `/dev/zero`, which used to be read until memory ran out), a FIFO (which
//! used to hang forever), a file over the size limit, a key or trust list other users can read, a
//! directory they can write, and a certificate that does not parse or is not the key's. Each attempt runs
//! on a thread of its own and must answer within a bound, so a hang fails the test instead of stalling it.

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;

use link::{Identity, LinkError, Role, TrustStore};

/// Far above what a refusal takes (microseconds); only a hang reaches it.
const BOUND: Duration = Duration::from_secs(5);

fn scratch(name: &str) -> PathBuf {
    let directory = std::env::temp_dir().join(format!("link-refusal-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    directory
}

/// A directory holding a generated identity and an (empty) trust list, all private.
fn identity_directory(name: &str) -> PathBuf {
    let directory = scratch(name);
    Identity::load_or_generate(&directory, Role::Agent).expect("generates");
    TrustStore::default()
        .save(&directory, Role::Station)
        .expect("trust list");
    directory
}

/// Run `attempt` on its own thread; its error's message, or a failure if it succeeds or hangs.
fn refusal(attempt: impl FnOnce() -> Result<(), LinkError> + Send + 'static) -> String {
    let (sender, receiver) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = sender.send(attempt());
    });
    receiver
        .recv_timeout(BOUND)
        .expect("no answer within the bound: the read blocked")
        .expect_err("the unsafe file was accepted")
        .to_string()
}

fn load_identity(directory: &Path) -> impl FnOnce() -> Result<(), LinkError> + Send + 'static {
    let directory = directory.to_owned();
    move || Identity::load_or_generate(&directory, Role::Agent).map(drop)
}

fn load_trust(directory: &Path) -> impl FnOnce() -> Result<(), LinkError> + Send + 'static {
    let directory = directory.to_owned();
    move || TrustStore::load(&directory, Role::Station).map(drop)
}

fn key(directory: &Path) -> PathBuf {
    directory.join("agent-key.der")
}

fn trust(directory: &Path) -> PathBuf {
    TrustStore::path(directory, Role::Station)
}

fn chmod(path: &Path, mode: u32) {
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(mode)).expect("chmod");
}

#[test]
fn a_key_linked_to_dev_zero_is_refused_unread() {
    let directory = identity_directory("zero");
    std::fs::remove_file(key(&directory)).expect("removes");
    std::os::unix::fs::symlink("/dev/zero", key(&directory)).expect("links");
    let message = refusal(load_identity(&directory));
    assert!(
        message.contains(&key(&directory).display().to_string()) && message.contains("symbolic link"),
        "{message}"
    );
    let _ = std::fs::remove_dir_all(&directory);
}

#[test]
fn a_trust_list_linked_elsewhere_is_refused() {
    let directory = identity_directory("trust-link");
    let elsewhere = directory.join("elsewhere.txt");
    std::fs::rename(trust(&directory), &elsewhere).expect("moves");
    std::os::unix::fs::symlink(&elsewhere, trust(&directory)).expect("links");
    let message = refusal(load_trust(&directory));
    assert!(
        message.contains("trusted-stations.txt") && message.contains("symbolic link"),
        "{message}"
    );
    let _ = std::fs::remove_dir_all(&directory);
}

#[test]
fn a_fifo_in_place_of_the_key_is_refused_without_blocking() {
    let directory = identity_directory("fifo");
    std::fs::remove_file(key(&directory)).expect("removes");
    let made = std::process::Command::new("mkfifo")
        .arg(key(&directory))
        .status()
        .expect("mkfifo runs");
    assert!(made.success());
    chmod(&key(&directory), 0o600);
    let message = refusal(load_identity(&directory));
    assert!(
        message.contains(&key(&directory).display().to_string()) && message.contains("FIFO"),
        "{message}"
    );
    let _ = std::fs::remove_dir_all(&directory);
}

#[test]
fn a_trust_list_over_the_size_limit_is_refused() {
    let directory = identity_directory("large");
    let line = format!(
        "{}\n",
        Identity::generate(Role::Station).expect("id").fingerprint()
    );
    let text = line.repeat((link::files::SIZE_LIMIT as usize / line.len()) + 1);
    std::fs::write(trust(&directory), text).expect("writes");
    chmod(&trust(&directory), 0o600);
    let message = refusal(load_trust(&directory));
    assert!(
        message.contains("trusted-stations.txt") && message.contains("larger than 64 KiB"),
        "{message}"
    );
    let _ = std::fs::remove_dir_all(&directory);
}

#[test]
fn a_key_or_trust_list_others_can_read_is_refused_with_the_fix() {
    let directory = identity_directory("mode");
    chmod(&key(&directory), 0o644);
    let message = refusal(load_identity(&directory));
    let shown = key(&directory).display().to_string();
    assert_eq!(
        message,
        format!("{shown} is readable by other users (mode 0644); run: chmod 600 {shown}")
    );
    chmod(&key(&directory), 0o600);
    chmod(&trust(&directory), 0o620);
    let message = refusal(load_trust(&directory));
    let shown = trust(&directory).display().to_string();
    assert_eq!(
        message,
        format!("{shown} is writable by other users (mode 0620); run: chmod 600 {shown}")
    );
    chmod(&trust(&directory), 0o600);
    // The fix given is the fix.
    Identity::load_or_generate(&directory, Role::Agent).expect("loads after chmod 600");
    TrustStore::load(&directory, Role::Station).expect("loads after chmod 600");
    let _ = std::fs::remove_dir_all(&directory);
}

#[test]
fn a_directory_others_can_write_is_refused() {
    let directory = identity_directory("directory");
    chmod(&directory, 0o777);
    let message = refusal(load_identity(&directory));
    let shown = directory.display().to_string();
    assert_eq!(
        message,
        format!("{shown} is writable by other users (mode 0777); run: chmod 700 {shown}")
    );
    chmod(&directory, 0o700);
    let _ = std::fs::remove_dir_all(&directory);
}

#[test]
fn a_certificate_that_does_not_parse_or_is_not_the_keys_is_named() {
    let directory = identity_directory("certificate");
    let certificate = directory.join("agent-certificate.der");
    std::fs::write(&certificate, b"not a certificate").expect("writes");
    let message = refusal(load_identity(&directory));
    assert!(
        message.contains(&certificate.display().to_string())
            && message.contains("not a DER X.509 certificate"),
        "{message}"
    );
    // Another identity's certificate beside this key.
    let other = identity_directory("certificate-other");
    std::fs::copy(other.join("agent-certificate.der"), &certificate).expect("copies");
    let message = refusal(load_identity(&directory));
    assert!(
        message.contains(&certificate.display().to_string()) && message.contains("not the one of the key"),
        "{message}"
    );
    let _ = std::fs::remove_dir_all(&directory);
    let _ = std::fs::remove_dir_all(&other);
}
