//! The control seat: which connection commands the robot. Pure bookkeeping, so the rules are tested
//! without sockets:
//!
//! - a station whose handshake agrees takes the seat when it is free;
//! - it also takes the seat from *its own* older connection when that one has gone silent (a restarted
//!   station whose dead connection QUIC has not yet timed out), never from a live one, so two processes
//!   with one identity cannot take the robot from each other in a loop;
//! - otherwise it is read-only until it takes control explicitly ([`ControlSeat::take_over`]);
//! - the holder may release the seat; a disconnect frees it.

use std::time::Duration;

/// A connection, numbered by the server.
pub type ConnectionId = u64;

/// How long the holder's connection must have been silent (no datagram) before the same station's new
/// connection may take the seat from it: five missed 10 Hz heartbeats.
pub const SILENT_HOLDER: Duration = Duration::from_millis(500);

/// Who holds the seat.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Holder {
    /// The holder's connection.
    pub connection: ConnectionId,
    /// The holder's fingerprint, hex.
    pub station: String,
}

/// The outcome of an agreed handshake.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Admission {
    /// This connection holds the seat; `replaces` is the same station's older connection, to be closed.
    Control {
        /// The older connection that held the seat, if any.
        replaces: Option<ConnectionId>,
    },
    /// Read-only: `holder` holds the seat.
    ReadOnly {
        /// The station in control.
        holder: String,
    },
}

/// The seat.
#[derive(Debug, Clone, Default)]
pub struct ControlSeat {
    holder: Option<Holder>,
}

impl ControlSeat {
    /// Who holds the seat.
    pub fn holder(&self) -> Option<&Holder> {
        self.holder.as_ref()
    }

    /// Whether `connection` holds the seat.
    pub fn controls(&self, connection: ConnectionId) -> bool {
        self.holder
            .as_ref()
            .is_some_and(|holder| holder.connection == connection)
    }

    /// `connection` from `station` finished an agreed handshake; the holder's connection has been silent
    /// for `holder_silence` (ignored when the seat is free).
    pub fn admit(&mut self, connection: ConnectionId, station: &str, holder_silence: Duration) -> Admission {
        match &self.holder {
            None => {
                self.holder = Some(Holder {
                    connection,
                    station: station.to_owned(),
                });
                Admission::Control { replaces: None }
            }
            Some(holder) if holder.station == station && holder_silence >= SILENT_HOLDER => {
                let replaces = Some(holder.connection);
                self.holder = Some(Holder {
                    connection,
                    station: station.to_owned(),
                });
                Admission::Control { replaces }
            }
            Some(holder) => Admission::ReadOnly {
                holder: holder.station.clone(),
            },
        }
    }

    /// `connection` from `station` takes the seat; returns the previous holder, if any.
    pub fn take_over(&mut self, connection: ConnectionId, station: &str) -> Option<Holder> {
        self.holder.replace(Holder {
            connection,
            station: station.to_owned(),
        })
    }

    /// The holder lets go; returns whether `connection` held the seat.
    pub fn release(&mut self, connection: ConnectionId) -> bool {
        let held = self.controls(connection);
        if held {
            self.holder = None;
        }
        held
    }

    /// `connection` closed; returns whether it held the seat (which is now free).
    pub fn disconnected(&mut self, connection: ConnectionId) -> bool {
        self.release(connection)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const QUIET: Duration = Duration::ZERO;

    #[test]
    fn the_first_station_controls_and_a_second_one_is_read_only() {
        let mut seat = ControlSeat::default();
        assert_eq!(seat.admit(1, "a", QUIET), Admission::Control { replaces: None });
        assert_eq!(
            seat.admit(2, "b", Duration::from_secs(10)),
            Admission::ReadOnly { holder: "a".into() },
            "another station never takes the seat by connecting, however silent the holder"
        );
        assert!(seat.controls(1) && !seat.controls(2));
    }

    #[test]
    fn a_station_replaces_only_its_own_silent_connection() {
        let mut seat = ControlSeat::default();
        seat.admit(1, "a", QUIET);
        assert_eq!(
            seat.admit(2, "a", Duration::from_millis(100)),
            Admission::ReadOnly { holder: "a".into() },
            "a live connection of the same identity keeps the seat: no ping-pong"
        );
        assert_eq!(
            seat.admit(3, "a", SILENT_HOLDER),
            Admission::Control { replaces: Some(1) }
        );
        assert!(seat.controls(3));
    }

    #[test]
    fn takeover_release_and_disconnect() {
        let mut seat = ControlSeat::default();
        seat.admit(1, "a", QUIET);
        seat.admit(2, "b", QUIET);
        let previous = seat.take_over(2, "b");
        assert_eq!(previous.map(|holder| holder.connection), Some(1));
        assert!(seat.controls(2));
        assert!(!seat.release(1), "only the holder can release");
        assert!(seat.disconnected(2));
        assert!(seat.holder().is_none());
        assert_eq!(seat.admit(4, "c", QUIET), Admission::Control { replaces: None });
    }
}
