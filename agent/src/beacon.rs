//! The agent's discovery beacon: once a second, a signed [`link::Beacon`] (its name, link port and
//! software, signed with the key of its pinned certificate) to each `--beacon` address, usually the
//! robots' network broadcast address. `station discover` lists what it hears (docs/fleet.md). The sender
//! is an ordinary thread outside the body loop; a failed send is logged once and retried next second.

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use link::{Beacon, Identity};

/// How often a beacon goes out.
pub const PERIOD: Duration = Duration::from_secs(1);

/// A running beacon sender; stopped when dropped.
#[derive(Debug)]
pub struct BeaconSender {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl BeaconSender {
    /// Start sending `name`'s beacons to `destinations`, signed by `identity`.
    pub fn start(
        identity: Identity,
        destinations: Vec<SocketAddr>,
        name: String,
        link_port: u16,
    ) -> std::io::Result<Self> {
        let socket = UdpSocket::bind(("0.0.0.0", 0))?;
        socket.set_broadcast(true)?;
        let stop = Arc::new(AtomicBool::new(false));
        let stopping = Arc::clone(&stop);
        let thread = std::thread::Builder::new()
            .name("agent-beacon".into())
            .spawn(move || send_loop(&socket, &identity, &destinations, name, link_port, &stopping))?;
        Ok(BeaconSender {
            stop,
            thread: Some(thread),
        })
    }
}

impl Drop for BeaconSender {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn send_loop(
    socket: &UdpSocket,
    identity: &Identity,
    destinations: &[SocketAddr],
    name: String,
    link_port: u16,
    stop: &AtomicBool,
) {
    let mut beacon = Beacon {
        name,
        link_port,
        software: format!("agent {}", env!("CARGO_PKG_VERSION")),
        sequence: 0,
        sent_unix_ms: 0,
    };
    let mut reported = false;
    while !stop.load(Ordering::Relaxed) {
        beacon.sent_unix_ms = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map(|time| u64::try_from(time.as_millis()).unwrap_or(u64::MAX))
            .unwrap_or(0);
        let result = beacon
            .sign(identity)
            .map_err(|error| error.to_string())
            .and_then(|bytes| {
                destinations.iter().try_for_each(|destination| {
                    socket
                        .send_to(&bytes, destination)
                        .map(|_| ())
                        .map_err(|error| format!("to {destination}: {error}"))
                })
            });
        match result {
            Err(error) if !reported => {
                crate::log::line(format_args!("beacon not sent ({error}); retrying every second"));
                reported = true;
            }
            Err(_) => {}
            Ok(()) => reported = false,
        }
        beacon.sequence += 1;
        // Sleep in short slices so that stopping never waits a whole period.
        for _ in 0..10 {
            if stop.load(Ordering::Relaxed) {
                return;
            }
            std::thread::sleep(PERIOD / 10);
        }
    }
}

/// The robot's host name (`/proc/sys/kernel/hostname`), the beacon's name unless `--name` is given.
pub fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .map(|name| name.trim().to_owned())
        .ok()
        .filter(|name| !name.is_empty())
        .unwrap_or_else(|| "nao".to_owned())
}
