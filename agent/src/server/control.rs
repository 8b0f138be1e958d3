//! One station in control, the others read-only: the agent's side of [`robot::seat`]. Every connection
//! is registered here with its fingerprint, its outgoing message queue and, while it is read-only, its
//! own handshake gate; the station in control uses the executor's gate. Every message from the reliable
//! stream and every datagram goes through [`Registry::message`] and [`Registry::datagram`], which decide
//! by the connection's role. Lock order: the registry first, then the executor.

use std::collections::HashMap;
use std::time::Duration;

use protocol::{
    AgentDatagram, AgentEvent, AgentMessage, Command, ControlCause, ControlNotice, Reply, StationDatagram,
    StationMessage,
};
use robot::executor::session::Session;
use robot::executor::{Executor, ObserverRequest};
use robot::seat::{Admission, ConnectionId, ControlSeat};
use tokio::sync::mpsc;

/// One registered connection.
#[derive(Debug)]
struct Peer {
    station: String,
    quic: quinn::Connection,
    outgoing: mpsc::Sender<AgentMessage>,
    /// Robot time of the last datagram from this connection.
    last_heard: Duration,
    /// The handshake gate while read-only (the holder's lives in the executor).
    gate: Option<Session>,
}

/// Every connection and the seat.
#[derive(Debug, Default)]
pub struct Registry {
    seat: ControlSeat,
    peers: HashMap<ConnectionId, Peer>,
    next: ConnectionId,
}

impl Registry {
    /// Register a new connection from `station`; it is read-only until its handshake agrees.
    pub fn open(
        &mut self,
        station: String,
        quic: quinn::Connection,
        outgoing: mpsc::Sender<AgentMessage>,
        now: Duration,
    ) -> ConnectionId {
        self.next += 1;
        self.peers.insert(
            self.next,
            Peer {
                station,
                quic,
                outgoing,
                last_heard: now,
                gate: Some(Session::default()),
            },
        );
        self.next
    }

    /// A message from `connection`'s stream; returns the reply, then what else this connection must be
    /// sent after it (its control notices). Notices for other connections are queued on theirs at once.
    pub fn message(
        &mut self,
        executor: &mut Executor,
        connection: ConnectionId,
        now: Duration,
        message: StationMessage,
    ) -> (AgentMessage, Vec<AgentMessage>) {
        let mut notices = Vec::new();
        let reply = if self.seat.controls(connection) {
            self.holder_message(executor, connection, now, message, &mut notices)
        } else {
            self.observer_message(executor, connection, now, message, &mut notices)
        };
        let own = self.send_others(connection, notices);
        (reply, own)
    }

    fn holder_message(
        &mut self,
        executor: &mut Executor,
        connection: ConnectionId,
        now: Duration,
        message: StationMessage,
        notices: &mut Vec<(ConnectionId, ControlNotice)>,
    ) -> AgentMessage {
        let release = matches!(
            &message,
            StationMessage::Command(envelope) if envelope.command == Command::ReleaseControl
        );
        let reply = executor.handle_message(now, message);
        if release && matches!(reply, AgentMessage::Reply(Reply::Ack { .. })) {
            self.seat.release(connection);
            let gate = executor.release_control(now);
            let station = self.station(connection);
            crate::log::line(format_args!(
                "station {station} released control; the robot is disarmed"
            ));
            if let Some(peer) = self.peers.get_mut(&connection) {
                peer.gate = Some(gate);
            }
            notices.push((connection, notice(false, None, ControlCause::Released)));
            self.notify_others(connection, None, ControlCause::Freed, notices);
        }
        reply
    }

    fn observer_message(
        &mut self,
        executor: &mut Executor,
        connection: ConnectionId,
        now: Duration,
        message: StationMessage,
        notices: &mut Vec<(ConnectionId, ControlNotice)>,
    ) -> AgentMessage {
        let holder = self.seat.holder().map(|holder| holder.station.clone());
        let Some(peer) = self.peers.get_mut(&connection) else {
            return AgentMessage::Hello(executor.hello().clone());
        };
        let gate = peer.gate.get_or_insert_with(Session::default);
        match message {
            StationMessage::Hello(theirs) => {
                gate.hello(executor.hello(), &theirs);
                let ours = AgentMessage::Hello(executor.hello().clone());
                if let robot::executor::session::Handshake::Mismatch(reason) = gate.handshake() {
                    crate::log::line(format_args!(
                        "station {} runs another version ({reason}; it says \"{}\"): telemetry only",
                        peer.station, theirs.software
                    ));
                }
                if gate.agreed() {
                    self.admit(executor, connection, now, notices);
                }
                ours
            }
            StationMessage::Command(envelope) => {
                let (reply, request) =
                    executor.handle_observer_command(now, gate, envelope, holder.as_deref());
                if request == ObserverRequest::TakeControl {
                    self.take_over(executor, connection, now, notices);
                }
                AgentMessage::Reply(reply)
            }
        }
    }

    /// An agreed handshake: the seat if it is free (or held by this station's silent connection),
    /// read-only otherwise.
    fn admit(
        &mut self,
        executor: &mut Executor,
        connection: ConnectionId,
        now: Duration,
        notices: &mut Vec<(ConnectionId, ControlNotice)>,
    ) {
        let station = self.station(connection);
        let silence = self
            .seat
            .holder()
            .and_then(|holder| self.peers.get(&holder.connection))
            .map_or(Duration::MAX, |peer| now.saturating_sub(peer.last_heard));
        match self.seat.admit(connection, &station, silence) {
            Admission::Control { replaces } => {
                executor.adopt(self.take_gate(connection));
                if let Some(old) = replaces.and_then(|old| self.peers.get(&old)) {
                    crate::log::line(format_args!(
                        "station {station} reconnected: its silent older connection is closed"
                    ));
                    old.quic
                        .close(1u32.into(), b"replaced by a newer connection of the same station");
                }
                crate::log::line(format_args!("station {station} controls the robot"));
                notices.push((connection, notice(true, Some(station), ControlCause::Connected)));
            }
            Admission::ReadOnly { holder } => {
                crate::log::line(format_args!(
                    "station {station} is read-only: station {holder} controls the robot"
                ));
                notices.push((connection, notice(false, Some(holder), ControlCause::Occupied)));
            }
        }
    }

    fn take_over(
        &mut self,
        executor: &mut Executor,
        connection: ConnectionId,
        now: Duration,
        notices: &mut Vec<(ConnectionId, ControlNotice)>,
    ) {
        let station = self.station(connection);
        let gate = self.take_gate(connection);
        let previous = self.seat.take_over(connection, &station);
        let old_gate = executor.hand_over(now, gate);
        let from = previous.as_ref().map(|holder| holder.station.clone());
        crate::log::line(format_args!(
            "station {station} took control from {}; the robot is disarmed",
            from.as_deref()
                .map_or_else(|| "nobody".to_owned(), |from| format!("station {from}"))
        ));
        if let Some(previous) = previous
            && let Some(peer) = self.peers.get_mut(&previous.connection)
        {
            peer.gate = Some(old_gate);
            notices.push((
                previous.connection,
                notice(
                    false,
                    Some(station.clone()),
                    ControlCause::TakenOver { by: station.clone() },
                ),
            ));
        }
        notices.push((
            connection,
            notice(true, Some(station.clone()), ControlCause::TookOver { from }),
        ));
        self.notify_others_except(&[connection], Some(&station), notices);
    }

    /// A datagram from `connection`; returns the answer to send back (a heartbeat echo).
    pub fn datagram(
        &mut self,
        executor: &mut Executor,
        connection: ConnectionId,
        now: Duration,
        datagram: StationDatagram,
    ) -> Option<AgentDatagram> {
        if let Some(peer) = self.peers.get_mut(&connection) {
            peer.last_heard = now;
        }
        if self.seat.controls(connection) {
            executor.handle_datagram(now, datagram)
        } else {
            executor.handle_observer_datagram(now, datagram)
        }
    }

    /// `connection` closed. If it held control, control passes to another connection of the same station
    /// that has said Hello (its own reconnect, which found the old connection still alive), else it is
    /// free and the others are told.
    pub fn close(&mut self, executor: &mut Executor, connection: ConnectionId) {
        let station = self.station(connection);
        let held = self.seat.disconnected(connection);
        self.peers.remove(&connection);
        if !held {
            return;
        }
        let mut notices = Vec::new();
        let successor = self
            .peers
            .iter()
            .filter(|(_, peer)| peer.station == station)
            .filter(|(_, peer)| peer.gate.as_ref().is_some_and(Session::agreed))
            .map(|(&id, _)| id)
            .max();
        if let Some(successor) = successor {
            crate::log::line(format_args!(
                "station {station}: its older connection closed; its newer one controls the robot"
            ));
            self.seat.take_over(successor, &station);
            let gate = self.take_gate(successor);
            executor.adopt(gate);
            notices.push((
                successor,
                notice(true, Some(station.clone()), ControlCause::Connected),
            ));
            self.notify_others_except(&[successor], Some(&station), &mut notices);
        } else {
            crate::log::line(format_args!(
                "station {station} disconnected while in control: control is free"
            ));
            self.notify_others(connection, None, ControlCause::Freed, &mut notices);
        }
        self.send_others(connection, notices);
    }

    /// How many connections are open, and which station holds control.
    pub fn summary(&self) -> (usize, Option<String>) {
        (
            self.peers.len(),
            self.seat.holder().map(|holder| holder.station.clone()),
        )
    }

    /// A read-only connection's gate, taken out as it becomes the holder (the executor keeps the holder's).
    fn take_gate(&mut self, connection: ConnectionId) -> Session {
        self.peers
            .get_mut(&connection)
            .and_then(|peer| peer.gate.take())
            .unwrap_or_default()
    }

    fn station(&self, connection: ConnectionId) -> String {
        self.peers
            .get(&connection)
            .map_or_else(|| "unknown".to_owned(), |peer| peer.station.clone())
    }

    fn notify_others(
        &self,
        except: ConnectionId,
        holder: Option<&str>,
        cause: ControlCause,
        notices: &mut Vec<(ConnectionId, ControlNotice)>,
    ) {
        for &id in self.peers.keys().filter(|&&id| id != except) {
            notices.push((id, notice(false, holder.map(str::to_owned), cause.clone())));
        }
    }

    /// Tell read-only stations other than `except` who holds control now.
    fn notify_others_except(
        &self,
        except: &[ConnectionId],
        holder: Option<&str>,
        notices: &mut Vec<(ConnectionId, ControlNotice)>,
    ) {
        let Some(holder) = holder else { return };
        for (&id, peer) in &self.peers {
            // Only stations that said Hello care; the rest are monitors.
            let agreed = peer.gate.as_ref().is_some_and(Session::agreed);
            if !except.contains(&id) && !notices.iter().any(|(to, _)| *to == id) && agreed {
                notices.push((id, notice(false, Some(holder.to_owned()), ControlCause::Occupied)));
            }
        }
    }

    /// Queue the notices for other connections behind whatever each is sending now, and return this
    /// connection's own. A full queue drops a notice (that station learns its role from its next refusal);
    /// nothing here waits while holding the lock.
    fn send_others(
        &self,
        connection: ConnectionId,
        notices: Vec<(ConnectionId, ControlNotice)>,
    ) -> Vec<AgentMessage> {
        let mut own = Vec::new();
        for (id, notice) in notices {
            let message = AgentMessage::Event(AgentEvent::Control(notice));
            if id == connection {
                own.push(message);
            } else if let Some(peer) = self.peers.get(&id) {
                let _ = peer.outgoing.try_send(message);
            }
        }
        own
    }
}

fn notice(in_control: bool, holder: Option<String>, cause: ControlCause) -> ControlNotice {
    ControlNotice {
        in_control,
        holder,
        cause,
    }
}
