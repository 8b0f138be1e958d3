//! Listening for the agents' discovery beacons ([`link::beacon`]): every robot heard within a time, with
//! the fingerprint its signature proves, whether this station pins it, and its inventory name.
//!
//! Why a signed UDP beacon rather than mDNS: the robots' network at a competition or in a lab is often
//! a plain access point where multicast is filtered or rate-limited, NAO images differ in whether they
//! run Avahi, and an mDNS record is unauthenticated, so any machine can announce itself as a known
//! robot. One broadcast datagram a second needs nothing on the robot but the agent, and its signature by
//! the agent's own key means a name can be trusted exactly as far as its fingerprint is pinned.
//! Beacons that do not verify are counted and shown, never listed as robots; a repeated or older
//! sequence number from a fingerprint already heard (a replay) is ignored.

use std::collections::BTreeMap;
use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use link::{Beacon, BeaconError, Fingerprint};

use super::inventory::Inventory;

/// One robot heard.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Seen {
    /// The fingerprint its beacon's signature proves.
    pub fingerprint: Fingerprint,
    /// The name it gives.
    pub name: String,
    /// Its link's address: the beacon's source address with the link port it gives.
    pub address: SocketAddr,
    /// Its software.
    pub software: String,
    /// Beacons heard from it.
    pub beacons: u64,
    /// The last sequence number heard.
    pub sequence: u64,
    /// Whether this station pins its fingerprint.
    pub paired: bool,
    /// The inventory robot with that fingerprint (or, when the inventory pins none, with its name).
    pub inventory_name: Option<String>,
}

/// Everything heard in one listening session.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Heard {
    /// Robots by fingerprint.
    pub robots: BTreeMap<Fingerprint, Seen>,
    /// Datagrams whose signature did not verify: the fingerprint claimed, the sender, how many.
    pub forged: Vec<(Fingerprint, SocketAddr, u64)>,
    /// Datagrams that were not beacons at all.
    pub malformed: u64,
    /// Beacons ignored as replays (a sequence number not above the last one heard).
    pub replayed: u64,
}

impl Heard {
    /// Take one datagram from `source`.
    pub fn take(
        &mut self,
        datagram: &[u8],
        source: SocketAddr,
        trusted: &[Fingerprint],
        inventory: Option<&Inventory>,
    ) {
        match Beacon::verify(datagram) {
            Ok(verified) => {
                let beacon = verified.beacon;
                let address = SocketAddr::new(source.ip(), beacon.link_port);
                if let Some(seen) = self.robots.get_mut(&verified.fingerprint) {
                    if beacon.sequence <= seen.sequence && beacon.sequence != 0 {
                        self.replayed += 1;
                        return;
                    }
                    seen.beacons += 1;
                    seen.sequence = beacon.sequence;
                    seen.address = address;
                    seen.name = beacon.name;
                    seen.software = beacon.software;
                    return;
                }
                let inventory_name = inventory.and_then(|inventory| {
                    inventory
                        .robots
                        .iter()
                        .find(|robot| robot.fingerprint == Some(verified.fingerprint))
                        .or_else(|| {
                            inventory
                                .robots
                                .iter()
                                .find(|robot| robot.fingerprint.is_none() && robot.name == beacon.name)
                        })
                        .map(|robot| robot.name.clone())
                });
                self.robots.insert(
                    verified.fingerprint,
                    Seen {
                        fingerprint: verified.fingerprint,
                        name: beacon.name,
                        address,
                        software: beacon.software,
                        beacons: 1,
                        sequence: beacon.sequence,
                        paired: trusted.contains(&verified.fingerprint),
                        inventory_name,
                    },
                );
            }
            Err(BeaconError::BadSignature { fingerprint, .. }) => {
                match self
                    .forged
                    .iter_mut()
                    .find(|(claimed, from, _)| *claimed == fingerprint && *from == source)
                {
                    Some((_, _, count)) => *count += 1,
                    None => self.forged.push((fingerprint, source, 1)),
                }
            }
            Err(_) => self.malformed += 1,
        }
    }
}

/// Listen on `socket` for `duration`, taking every datagram.
pub fn listen(
    socket: &UdpSocket,
    duration: Duration,
    trusted: &[Fingerprint],
    inventory: Option<&Inventory>,
) -> std::io::Result<Heard> {
    let deadline = Instant::now() + duration;
    let mut heard = Heard::default();
    let mut buffer = vec![0_u8; link::beacon::MAX_SIZE + 1];
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        if left.is_zero() {
            return Ok(heard);
        }
        socket.set_read_timeout(Some(left.max(Duration::from_millis(1))))?;
        match socket.recv_from(&mut buffer) {
            Ok((length, source)) => {
                let datagram = buffer.get(..length).unwrap_or_default();
                heard.take(datagram, source, trusted, inventory);
            }
            Err(error)
                if matches!(
                    error.kind(),
                    std::io::ErrorKind::WouldBlock
                        | std::io::ErrorKind::TimedOut
                        | std::io::ErrorKind::Interrupted
                ) => {}
            Err(error) => return Err(error),
        }
    }
}

/// The table `station discover` prints.
pub fn table(heard: &Heard) -> String {
    let mut out = String::new();
    if heard.robots.is_empty() {
        out.push_str("no robots heard\n");
    } else {
        out.push_str(&format!(
            "{:<16} {:<22} {:<8} {:<16} {:<14} {:>7}  FINGERPRINT\n",
            "NAME", "LINK ADDRESS", "PAIRED", "INVENTORY", "SOFTWARE", "BEACONS"
        ));
        for seen in heard.robots.values() {
            out.push_str(&format!(
                "{:<16} {:<22} {:<8} {:<16} {:<14} {:>7}  {}\n",
                seen.name,
                seen.address.to_string(),
                if seen.paired { "yes" } else { "NO" },
                seen.inventory_name.as_deref().unwrap_or("-"),
                seen.software,
                seen.beacons,
                seen.fingerprint
            ));
        }
    }
    for (fingerprint, source, count) in &heard.forged {
        out.push_str(&format!(
            "refused {count} beacon(s) from {source} claiming {fingerprint}: its signature does not verify\n"
        ));
    }
    if heard.malformed > 0 {
        out.push_str(&format!("{} datagrams that are not beacons\n", heard.malformed));
    }
    if heard.replayed > 0 {
        out.push_str(&format!("{} replayed beacons ignored\n", heard.replayed));
    }
    out
}
