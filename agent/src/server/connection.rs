//! One station connection on the agent: the reliable stream feeds the executor's message handler and
//! carries replies and events back; datagrams feed its datagram handler (heartbeat echoes go straight
//! back); every new frame from the body loop leaves as a datagram. When the connection ends, the tasks
//! end with it and the executor carries on alone, which is exactly when the watchdog matters.

use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

use link::channel::{receive_datagram, send_datagram};
use link::{AgentConnection, DropCounters};
use protocol::{AgentDatagram, AgentEvent, AgentMessage, RobotIdentity, SensorFrame, StationDatagram};
use tokio::sync::{broadcast, mpsc, watch};

use robot::executor::Executor;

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
}

/// Serve one connection until it closes.
pub async fn serve(connection: AgentConnection, context: ConnectionContext) {
    if let Ok(mut executor) = context.executor.lock() {
        executor.connection_opened();
    }
    let quic = connection.connection.clone();
    let datagrams = tokio::spawn(datagram_task(quic.clone(), context.clone()));
    let frames = tokio::spawn(frame_task(quic.clone(), context.frames.clone()));
    let stream = tokio::spawn(stream_task(connection, context));
    let reason = quic.closed().await;
    crate::log::line(format_args!("station connection closed: {reason}"));
    for task in [datagrams, frames, stream] {
        task.abort();
    }
}

async fn stream_task(connection: AgentConnection, context: ConnectionContext) {
    let Ok((mut writer, mut reader)) = connection.accept_stream(Arc::clone(&context.counters)).await else {
        return;
    };
    let (outgoing, mut queue) = mpsc::channel::<AgentMessage>(256);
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
        let reply = match context.executor.lock() {
            Ok(mut executor) => executor.handle_message(now, message),
            Err(_) => break,
        };
        let answered_hello = matches!(reply, AgentMessage::Hello(_));
        if outgoing.send(reply).await.is_err() {
            break;
        }
        // The station learns which robot it talks to right after the handshake.
        if answered_hello
            && let Some(identity) = context.identity.get()
            && outgoing
                .send(AgentMessage::Robot(identity.clone()))
                .await
                .is_err()
        {
            break;
        }
    }
    event_task.abort();
    drop(outgoing);
    let _ = writer_task.await;
}

async fn datagram_task(connection: quinn::Connection, context: ConnectionContext) {
    let mut buffer = Vec::new();
    while let Ok(datagram) = receive_datagram::<StationDatagram>(&connection, &context.counters).await {
        let now = context.start.elapsed();
        let answer = match context.executor.lock() {
            Ok(mut executor) => executor.handle_datagram(now, datagram),
            Err(_) => break,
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
