//! One station connection on the agent: the reliable stream feeds the [`Registry`], which routes each
//! message by the connection's role (the station in control reaches the executor; a read-only one only
//! its emergency stop and its request to take control), and carries replies, control notices and events
//! back; datagrams go the same way (heartbeat echoes go straight back); every new frame from the body
//! loop leaves as a datagram. When the connection ends, the tasks end with it and the executor carries
//! on alone, which is exactly when the watchdog matters.

use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

use link::channel::{receive_datagram, send_datagram};
use link::{AgentConnection, DropCounters};
use protocol::{AgentDatagram, AgentEvent, AgentMessage, RobotIdentity, SensorFrame, StationDatagram};
use tokio::sync::{broadcast, mpsc, watch};

use robot::executor::Executor;
use robot::seat::ConnectionId;

use super::control::Registry;

/// What a connection needs from the agent.
#[derive(Debug, Clone)]
pub struct ConnectionContext {
    /// The executor.
    pub executor: Arc<Mutex<Executor>>,
    /// The robot clock's origin.
    pub start: Instant,
    /// Frames from the body loop.
    pub frames: watch::Receiver<Option<SensorFrame>>,
    /// Events from the body loop.
    pub events: broadcast::Sender<AgentEvent>,
    /// Where bad input is counted.
    pub counters: Arc<DropCounters>,
    /// Which robot the body is, once it has said so.
    pub identity: Arc<OnceLock<RobotIdentity>>,
    /// Every connection and who is in control.
    pub registry: Arc<Mutex<Registry>>,
}

/// Serve one connection until it closes.
pub async fn serve(connection: AgentConnection, context: ConnectionContext) {
    let quic = connection.connection.clone();
    let station = connection
        .peer
        .as_ref()
        .map_or_else(|| "unknown".to_owned(), ToString::to_string);
    let (outgoing, queue) = mpsc::channel::<AgentMessage>(256);
    let Ok(id) = context.registry.lock().map(|mut registry| {
        registry.open(
            station.clone(),
            quic.clone(),
            outgoing.clone(),
            context.start.elapsed(),
        )
    }) else {
        quic.close(2u32.into(), b"agent internal error");
        return;
    };
    let datagrams = tokio::spawn(datagram_task(quic.clone(), context.clone(), id));
    let frames = tokio::spawn(frame_task(quic.clone(), context.frames.clone()));
    let stream = tokio::spawn(stream_task(connection, context.clone(), id, outgoing, queue));
    let reason = quic.closed().await;
    crate::log::line(format_args!("station {station} disconnected: {reason}"));
    for task in [datagrams, frames, stream] {
        task.abort();
    }
    if let Ok(mut registry) = context.registry.lock()
        && let Ok(mut executor) = context.executor.lock()
    {
        registry.close(&mut executor, id);
    }
}

async fn stream_task(
    connection: AgentConnection,
    context: ConnectionContext,
    id: ConnectionId,
    outgoing: mpsc::Sender<AgentMessage>,
    mut queue: mpsc::Receiver<AgentMessage>,
) {
    let Ok((mut writer, mut reader)) = connection.accept_stream(Arc::clone(&context.counters)).await else {
        return;
    };
    let writer_task = tokio::spawn(async move {
        while let Some(message) = queue.recv().await {
            if writer.send(&message).await.is_err() {
                break;
            }
        }
    });
    let mut events = context.events.subscribe();
    let event_outgoing = outgoing.clone();
    let event_task = tokio::spawn(async move {
        loop {
            match events.recv().await {
                // Events are advisory: if the station cannot keep up they are dropped, never queued forever.
                Ok(event) => {
                    let _ = event_outgoing.try_send(AgentMessage::Event(event));
                }
                Err(broadcast::error::RecvError::Lagged(_)) => continue,
                Err(broadcast::error::RecvError::Closed) => break,
            }
        }
    });
    while let Ok(Some(message)) = reader.next().await {
        let now = context.start.elapsed();
        let Some((reply, notices)) = handle(&context, id, now, message) else {
            // A poisoned lock: this connection can no longer be served safely; the body loop's own
            // failsafe runs regardless.
            connection.connection.close(2u32.into(), b"agent internal error");
            break;
        };
        let answered_hello = matches!(reply, AgentMessage::Hello(_));
        if outgoing.send(reply).await.is_err() {
            break;
        }
        // The station learns which robot it talks to right after the handshake, then its role.
        if answered_hello
            && let Some(identity) = context.identity.get()
            && outgoing
                .send(AgentMessage::Robot(identity.clone()))
                .await
                .is_err()
        {
            break;
        }
        for notice in notices {
            if outgoing.send(notice).await.is_err() {
                break;
            }
        }
    }
    event_task.abort();
    drop(outgoing);
    let _ = writer_task.await;
}

/// One message through the registry, under its lock and then the executor's.
fn handle(
    context: &ConnectionContext,
    id: ConnectionId,
    now: std::time::Duration,
    message: protocol::StationMessage,
) -> Option<(AgentMessage, Vec<AgentMessage>)> {
    let mut registry = context.registry.lock().ok()?;
    let mut executor = context.executor.lock().ok()?;
    Some(registry.message(&mut executor, id, now, message))
}

async fn datagram_task(connection: quinn::Connection, context: ConnectionContext, id: ConnectionId) {
    let mut buffer = Vec::new();
    while let Ok(datagram) = receive_datagram::<StationDatagram>(&connection, &context.counters).await {
        let now = context.start.elapsed();
        let answer = {
            let Ok(mut registry) = context.registry.lock() else {
                break;
            };
            let Ok(mut executor) = context.executor.lock() else {
                break;
            };
            registry.datagram(&mut executor, id, now, datagram)
        };
        if let Some(answer) = answer {
            let _ = send_datagram(&connection, &answer, &mut buffer);
        }
    }
}

async fn frame_task(connection: quinn::Connection, mut frames: watch::Receiver<Option<SensorFrame>>) {
    let mut buffer = Vec::new();
    while frames.changed().await.is_ok() {
        let frame = *frames.borrow_and_update();
        if let Some(frame) = frame {
            // A full send buffer drops this frame; the next one supersedes it anyway.
            let _ = send_datagram(&connection, &AgentDatagram::Sensors(frame), &mut buffer);
        }
    }
}
