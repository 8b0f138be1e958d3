//! Lockstep sessions: the simulator, the agent's executor and the station's core in one loop on a virtual
//! clock, with no network — faster than real time and bit-for-bit deterministic for a seed.
//!
//! The loop is the live data path with the sockets taken out: the simulator plays the body, the executor
//! is the agent's own, and the station's commands and datagrams are handed to the executor directly. Every
//! 12 ms cycle: the body is read, the executor runs, the station steps on the new frame, and its output is
//! delivered before the next cycle.

pub mod demonstration;
mod record;
pub mod walk;

use std::time::Duration;

use control::station::{OperatorEvent, Station, StationConfig, StepOutput, Tick};
use protocol::{Actuation, AgentEvent, AgentMessage, CommandEnvelope, Reply, SensorFrame, StationMessage};
use robot::executor::{Executor, ExecutorConfig};
use sim::{GroundTruth, SimConfig, SimError, Simulation};

pub use record::{LockstepRecorder, truth_record};

/// The LoLA cycle the loop advances by.
pub const CYCLE: Duration = Duration::from_millis(12);

/// Everything a lockstep session is built from.
#[derive(Debug, Clone)]
pub struct LockstepConfig {
    /// The simulator.
    pub sim: SimConfig,
    /// The agent's executor.
    pub executor: ExecutorConfig,
    /// The station's core.
    pub station: StationConfig,
}

impl LockstepConfig {
    /// The default simulator (noise, bias, pushes) on `course` with `seed`, the default executor, and
    /// `station`: what every batch tool runs.
    pub fn with_simulator(course: sim::Course, seed: u64, station: StationConfig) -> LockstepConfig {
        LockstepConfig {
            sim: SimConfig {
                course,
                seed,
                ..SimConfig::default()
            },
            executor: ExecutorConfig::default(),
            station,
        }
    }

    /// The same, with other pushes and actuation errors than the defaults.
    pub fn with_disturbances(mut self, disturbances: sim::DisturbanceConfig) -> LockstepConfig {
        self.sim.disturbances = disturbances;
        self
    }
}

/// What one cycle produced, for callers that record, score or display it.
#[derive(Debug)]
pub struct CycleReport<'a> {
    /// The frame the agent sent.
    pub frame: &'a SensorFrame,
    /// The simulator's truth after the cycle.
    pub truth: GroundTruth,
    /// What the station decided on that frame.
    pub output: &'a StepOutput,
    /// Replies to the commands delivered this cycle, with their identifiers.
    pub replies: &'a [Reply],
    /// Agent events this cycle.
    pub agent_events: &'a [AgentEvent],
}

/// A running lockstep session.
pub struct Lockstep {
    simulation: Simulation,
    executor: Executor,
    station: Station,
    now: Duration,
    next_command_id: u64,
    actuation: Actuation,
    frame: SensorFrame,
    output: StepOutput,
    replies: Vec<Reply>,
    agent_events: Vec<AgentEvent>,
}

impl Lockstep {
    /// Build the simulator, the executor and the station, and complete the handshake.
    pub fn new(config: LockstepConfig) -> Result<Lockstep, SimError> {
        let simulation = Simulation::new(config.sim)?;
        let mut executor = Executor::new(config.executor);
        executor.connection_opened();
        executor.handle_message(
            Duration::ZERO,
            StationMessage::Hello(crate::link_client::station_hello()),
        );
        Ok(Lockstep {
            simulation,
            executor,
            station: Station::new(config.station),
            now: Duration::ZERO,
            next_command_id: 1,
            actuation: sim::stand_actuation(),
            frame: SensorFrame::default(),
            output: StepOutput::default(),
            replies: Vec::new(),
            agent_events: Vec::new(),
        })
    }

    /// Simulated time so far.
    pub fn now(&self) -> Duration {
        self.now
    }

    /// The simulator, for pushes and terrain changes.
    pub fn simulation_mut(&mut self) -> &mut Simulation {
        &mut self.simulation
    }

    /// The station's core.
    pub fn station(&self) -> &Station {
        &self.station
    }

    /// One 12 ms cycle with the operator's events and the demonstration correction of this cycle.
    pub fn cycle(
        &mut self,
        events: &[OperatorEvent],
        demonstration: Option<protocol::HipCorrection>,
    ) -> CycleReport<'_> {
        let sensors = self.simulation.step(&self.actuation);
        let cycle = self.executor.cycle(self.now, &sensors);
        self.actuation = cycle.actuation;
        self.frame = cycle.frame;
        self.agent_events.clear();
        self.agent_events.extend(cycle.events);
        let tick = Tick {
            time: self.now,
            sensors: Some(&self.frame),
            demonstration,
            events,
        };
        self.station.step(&tick, &mut self.output);
        self.deliver();
        self.now += CYCLE;
        CycleReport {
            frame: &self.frame,
            truth: self.simulation.ground_truth(),
            output: &self.output,
            replies: &self.replies,
            agent_events: &self.agent_events,
        }
    }

    /// Hand the station's output to the executor, as the link would, with no loss and no delay.
    fn deliver(&mut self) {
        self.replies.clear();
        // Cloned, not drained: the commands stay in the output for the log.
        for command in self.output.commands.iter().cloned() {
            // Delivered at once, so any expiry after now would do; a link-like one second keeps the
            // envelope meaningful in the log.
            let expires = self.now + Duration::from_secs(1);
            let envelope = CommandEnvelope {
                id: self.next_command_id,
                command,
                expires_at_robot_ns: u64::try_from(expires.as_nanos()).unwrap_or(u64::MAX),
            };
            self.next_command_id += 1;
            match self
                .executor
                .handle_message(self.now, StationMessage::Command(envelope))
            {
                AgentMessage::Reply(reply) => self.replies.push(reply),
                AgentMessage::Event(event) => self.agent_events.push(event),
                AgentMessage::Hello(_) | AgentMessage::Robot(_) => {}
            }
        }
        for datagram in self.output.datagrams.iter().copied() {
            // Heartbeat echoes only feed the live link's round-trip statistics.
            let _echo = self.executor.handle_datagram(self.now, datagram);
        }
    }
}
