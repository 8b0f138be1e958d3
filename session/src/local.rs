//! A robot in this process: the simulator as the body and the robot core's executor, exactly as the agent
//! runs it on a NAO, with the station's commands handed over directly instead of over the link.

use std::time::Duration;

use control::station::StepOutput;
use protocol::{
    Actuation, AgentMessage, BodyKind, CommandEnvelope, RobotConfig, RobotIdentity, SensorFrame,
    StationMessage,
};
use robot::executor::{Executor, ExecutorConfig};
use sim::{GroundTruth, SimConfig, SimError, Simulation};

use super::{BodyCycles, News, RobotPort};

/// Whether the simulated robot is held upright until the core first stiffens its legs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Hold {
    /// Held in its starting stand until the legs are stiffened (the operator arms), as an operator holds
    /// a NAO they have just put down: an operator's session starts disarmed, and an unheld robot would
    /// drop before anyone could arm.
    UntilStiff,
    /// Never held: scripted sessions arm in their first cycle, and their results depend on it.
    Never,
}

/// The simulator and the robot core in this process.
pub struct LocalRobot {
    simulation: Simulation,
    executor: Executor,
    actuation: Actuation,
    frame: Option<SensorFrame>,
    next_command_id: u64,
    held: bool,
    news: News,
    cycles: u64,
}

impl LocalRobot {
    /// Build the simulator and the executor, and complete the handshake the link would.
    pub fn new(sim: SimConfig, executor: ExecutorConfig, hold: Hold) -> Result<LocalRobot, SimError> {
        let simulation = Simulation::new(sim)?;
        let mut executor = Executor::new(executor);
        executor.connection_opened();
        executor.handle_message(
            Duration::ZERO,
            StationMessage::Hello(crate::hello::station_hello()),
        );
        Ok(LocalRobot {
            simulation,
            executor,
            actuation: sim::stand_actuation(),
            frame: None,
            next_command_id: 1,
            held: hold == Hold::UntilStiff,
            news: News::default(),
            cycles: 0,
        })
    }

    /// Start the simulated robot over from its initial pose, held again until the legs are stiffened.
    pub fn reset(&mut self) {
        self.simulation.reset();
        self.actuation = sim::stand_actuation();
        self.held = true;
    }

    /// The robot core's executor, for what only the robot knows (its heading estimate).
    pub fn executor(&self) -> &Executor {
        &self.executor
    }

    /// The simulator.
    pub fn simulation(&self) -> &Simulation {
        &self.simulation
    }

    /// The simulator, for pushes and terrain changes.
    pub fn simulation_mut(&mut self) -> &mut Simulation {
        &mut self.simulation
    }
}

impl RobotPort for LocalRobot {
    fn sense(&mut self, now: Duration) -> bool {
        let sensors = self.simulation.step(&self.actuation);
        let cycle = self.executor.cycle(now, &sensors);
        self.held &= !cycle.actuation.legs_stiff();
        if !self.held {
            self.actuation = cycle.actuation;
        }
        self.frame = Some(cycle.frame);
        self.news.agent_events.extend(cycle.events);
        self.cycles += 1;
        true
    }

    fn frame(&self) -> Option<&SensorFrame> {
        self.frame.as_ref()
    }

    fn deliver(&mut self, now: Duration, output: &StepOutput) {
        for command in output.commands.iter().cloned() {
            // Delivered at once, so any expiry after now would do; a link-like one second keeps the
            // envelope meaningful.
            let expires = now + Duration::from_secs(1);
            let envelope = CommandEnvelope {
                id: self.next_command_id,
                command: command.clone(),
                expires_at_robot_ns: u64::try_from(expires.as_nanos()).unwrap_or(u64::MAX),
            };
            self.next_command_id += 1;
            match self
                .executor
                .handle_message(now, StationMessage::Command(envelope))
            {
                AgentMessage::Reply(reply) => self.news.outcomes.push((command, Ok(reply))),
                AgentMessage::Event(event) => self.news.agent_events.push(event),
                AgentMessage::Hello(_) | AgentMessage::Robot(_) => {}
            }
        }
        for datagram in output.datagrams.iter().copied() {
            // The heartbeats feed the executor's watchdog here as on the robot; their echoes only serve a
            // link's round-trip statistics, and there is no link.
            let _echo = self.executor.handle_datagram(now, datagram);
        }
    }

    fn take_news(&mut self, news: &mut News) {
        news.outcomes.append(&mut self.news.outcomes);
        news.agent_events.append(&mut self.news.agent_events);
    }

    fn link_statistics(&self) -> Option<link::LinkStatistics> {
        None
    }

    fn identity(&self) -> Option<RobotIdentity> {
        Some(RobotIdentity {
            kind: BodyKind::Simulator,
            config: RobotConfig {
                body_id: "SIM".to_owned(),
                body_version: env!("CARGO_PKG_VERSION").to_owned(),
                head_id: "SIM".to_owned(),
                head_version: env!("CARGO_PKG_VERSION").to_owned(),
            },
        })
    }

    fn simulator(&mut self) -> Option<&mut Simulation> {
        Some(&mut self.simulation)
    }

    fn truth(&self) -> Option<GroundTruth> {
        Some(self.simulation.ground_truth())
    }

    fn body_cycles(&self) -> Option<BodyCycles> {
        Some(BodyCycles {
            completed: self.cycles,
            missed: 0,
        })
    }
}
