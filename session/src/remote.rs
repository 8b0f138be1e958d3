//! A robot across the QUIC link: frames from the link's latest-value slot, commands on a sender thread so
//! a slow reply never stalls the control loop, datagrams (the core's heartbeats and corrections) sent at
//! once. The link is set to [`link::HeartbeatSource::Caller`], so the agent's watchdog hears this loop.

use std::sync::Arc;
use std::sync::mpsc::{Receiver, Sender};
use std::time::Duration;

use control::station::StepOutput;
use link::{BlockingStationLink, ControlState};
use protocol::{AgentEvent, Command, RobotIdentity, SensorFrame, StationDatagram};
use sim::{GroundTruth, Simulation};

use super::{BodyCycles, CommandOutcome, News, RobotPort};

/// The robot at the other end of a link.
pub struct RemoteRobot {
    link: Arc<BlockingStationLink>,
    commands: Option<Sender<Command>>,
    outcomes: Receiver<CommandOutcome>,
    sender: Option<std::thread::JoinHandle<()>>,
    events: Option<tokio::sync::broadcast::Receiver<AgentEvent>>,
    frame: Option<SensorFrame>,
    refused: Vec<CommandOutcome>,
}

impl RemoteRobot {
    /// Drive the robot behind `link`; starts the command sender thread.
    pub fn new(link: Arc<BlockingStationLink>) -> std::io::Result<RemoteRobot> {
        let (outcome_sender, outcomes) = std::sync::mpsc::channel();
        let (commands, queue) = std::sync::mpsc::channel::<Command>();
        let sending = Arc::clone(&link);
        let sender = std::thread::Builder::new()
            .name("station-commands".into())
            .spawn(move || {
                for command in queue {
                    let outcome = sending
                        .command(command.clone())
                        .map_err(|error| error.to_string());
                    if outcome_sender.send((command, outcome)).is_err() {
                        break;
                    }
                }
            })?;
        let events = link.inner().map(link::StationLink::subscribe_events);
        Ok(RemoteRobot {
            link,
            commands: Some(commands),
            outcomes,
            sender: Some(sender),
            events,
            frame: None,
            refused: Vec::new(),
        })
    }

    /// The link.
    pub fn link(&self) -> &Arc<BlockingStationLink> {
        &self.link
    }
}

impl Drop for RemoteRobot {
    fn drop(&mut self) {
        // Closing the queue ends the sender thread after the command in flight, if any.
        self.commands = None;
        if let Some(sender) = self.sender.take() {
            let _ = sender.join();
        }
    }
}

/// Why the station may not command the robot, for the operator.
pub fn describe_control(control: &ControlState) -> String {
    match control {
        ControlState::Allowed => "under control".to_owned(),
        ControlState::NotConnected => "not connected".to_owned(),
        ControlState::ReadOnly { holder: Some(holder) } => format!(
            "read-only: station {} controls the robot",
            protocol::short_fingerprint(holder)
        ),
        ControlState::ReadOnly { holder: None } => {
            "read-only: no station controls the robot; take control first".to_owned()
        }
        ControlState::TelemetryOnly(reason) => format!("telemetry only: {reason}"),
    }
}

impl RobotPort for RemoteRobot {
    fn sense(&mut self, _now: Duration) -> bool {
        let newest = self.link.latest_frame();
        let fresh = match (&newest, &self.frame) {
            (Some(newest), Some(seen)) => newest.sequence != seen.sequence,
            (Some(_), None) => true,
            (None, _) => false,
        };
        if fresh {
            self.frame = newest;
        }
        fresh
    }

    fn frame(&self) -> Option<&SensorFrame> {
        self.frame.as_ref()
    }

    fn deliver(&mut self, _now: Duration, output: &StepOutput) {
        let control = self.link.control();
        let allowed = control == ControlState::Allowed;
        let read_only = matches!(control, ControlState::ReadOnly { .. });
        for command in &output.commands {
            // A read-only station may still stop the robot, and ask for control.
            let stops_or_asks = matches!(command, Command::EmergencyStop | Command::TakeControl);
            if !(allowed || read_only && stops_or_asks) {
                let reason = format!("not sent: the agent is {}", describe_control(&control));
                self.refused.push((command.clone(), Err(reason)));
                continue;
            }
            if let Some(commands) = &self.commands
                && commands.send(command.clone()).is_err()
            {
                let reason = "not sent: the command sender has stopped".to_owned();
                self.refused.push((command.clone(), Err(reason)));
            }
        }
        for datagram in &output.datagrams {
            // Heartbeats always (the agent counts them only once the handshake agreed); corrections only
            // under control, as the link would refuse them anyway.
            let send = match datagram {
                StationDatagram::Heartbeat { .. } => true,
                StationDatagram::Correction { .. }
                | StationDatagram::WalkVelocity { .. }
                | StationDatagram::FootPlacement { .. } => allowed,
            };
            if send {
                let _ = self.link.send_datagram(datagram);
            }
        }
    }

    fn take_news(&mut self, news: &mut News) {
        news.outcomes.append(&mut self.refused);
        news.outcomes.extend(self.outcomes.try_iter());
        let Some(events) = self.events.as_mut() else {
            return;
        };
        use tokio::sync::broadcast::error::TryRecvError;
        loop {
            match events.try_recv() {
                Ok(event) => news.agent_events.push(event),
                Err(TryRecvError::Lagged(missed)) => news.missed_agent_events += missed,
                Err(TryRecvError::Empty | TryRecvError::Closed) => return,
            }
        }
    }

    fn link_statistics(&self) -> Option<link::LinkStatistics> {
        Some(self.link.statistics())
    }

    fn identity(&self) -> Option<RobotIdentity> {
        self.link.robot()
    }

    fn simulator(&mut self) -> Option<&mut Simulation> {
        None
    }

    fn truth(&self) -> Option<GroundTruth> {
        None
    }

    fn body_cycles(&self) -> Option<BodyCycles> {
        None
    }
}
