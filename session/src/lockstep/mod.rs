//! Lockstep sessions: the simulator, the agent's executor and the station's core in one loop on a virtual
//! clock, with no network — faster than real time and bit-for-bit deterministic for a seed.
//!
//! It is the one session driver ([`crate::Session`]) with a [`LocalRobot`] (the simulator as the
//! body, the robot core's executor) on a [`VirtualClock`]: the station's commands and datagrams are handed
//! to the executor directly. Every 12 ms cycle: the body is read, the executor runs, the station steps on
//! the new frame, and its output is delivered before the next cycle.

pub mod demonstration;
pub mod events;
pub mod imu;
mod record;
pub mod walk;

use std::time::Duration;

use control::station::{OperatorEvent, Station, StationConfig, StepOutput};
use protocol::{AgentEvent, SensorFrame};
use robot::executor::ExecutorConfig;
use sim::{GroundTruth, SimConfig, SimError, Simulation};

use crate::{CommandOutcome, Hold, LocalRobot, RobotPort, Session, VirtualClock};

pub use record::{LockstepRecorder, truth_record};

/// The LoLA cycle the loop advances by.
pub const CYCLE: Duration = crate::CYCLE;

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
    /// Replies to the commands delivered this cycle.
    pub outcomes: &'a [CommandOutcome],
    /// Agent events this cycle.
    pub agent_events: &'a [AgentEvent],
}

/// A running lockstep session: the one [`Session`] driver with the simulator and the robot core in this
/// process, on a virtual clock.
pub struct Lockstep {
    session: Session<LocalRobot, VirtualClock>,
    no_frame: SensorFrame,
}

impl Lockstep {
    /// Build the simulator, the executor and the station, and complete the handshake.
    pub fn new(config: LockstepConfig) -> Result<Lockstep, SimError> {
        let robot = LocalRobot::new(config.sim, config.executor, Hold::Never)?;
        Ok(Lockstep {
            session: Session::new(robot, VirtualClock::default(), Station::new(config.station)),
            no_frame: SensorFrame::default(),
        })
    }

    /// Simulated time of the next cycle (the time run so far).
    pub fn now(&self) -> Duration {
        self.session.next_time()
    }

    /// The simulator, for pushes and terrain changes.
    pub fn simulation_mut(&mut self) -> &mut Simulation {
        self.session.robot_mut().simulation_mut()
    }

    /// The robot's own heading estimate (gyroscope only, `robot::heading`), rad.
    pub fn heading_estimate(&self) -> f64 {
        self.session.robot().executor().heading().heading()
    }

    /// The robot's heading estimate and hold, with its learned gyroscope bias.
    pub fn heading_hold(&self) -> &robot::heading::HeadingHold {
        self.session.robot().executor().heading()
    }

    /// The station's core.
    pub fn station(&self) -> &Station {
        self.session.station()
    }

    /// The demonstrated foot placement the station sends from the next cycle on (`None`: none).
    pub fn set_demonstrated_placement(&mut self, placement: Option<protocol::FootPlacement>) {
        self.session.station_mut().set_demonstrated_placement(placement);
    }

    /// One 12 ms cycle with the operator's events and the demonstration correction of this cycle.
    pub fn cycle(
        &mut self,
        events: &[OperatorEvent],
        demonstration: Option<protocol::HipCorrection>,
    ) -> CycleReport<'_> {
        let _ = self.session.cycle(events, demonstration);
        let robot = self.session.robot();
        let news = self.session.news();
        CycleReport {
            // A local robot has a frame after every cycle; the default is never used.
            frame: robot.frame().unwrap_or(&self.no_frame),
            truth: robot.simulation().ground_truth(),
            output: self.session.output(),
            outcomes: &news.outcomes,
            agent_events: &news.agent_events,
        }
    }
}
