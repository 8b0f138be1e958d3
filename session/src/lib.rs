//! Sessions: how the station runs a robot, whatever the robot and the clock, and what it writes down.
//!
//! The operator's app (`station`) and the research tools (`lab`) both build on this crate: the session
//! driver below, [`lockstep`] (the driver on a virtual clock, with scripted walks), the one recorder
//! ([`record`]) and the log's topics ([`topics`]) with the robot in 3-D ([`transforms`]), the simulator's disturbances as command-line
//! arguments ([`disturbances`]), the calibration a session is configured from ([`setup`]: embedded
//! defaults, user overrides, flags), and the signal watcher that finishes an open recording
//! ([`signals`]).
//!
//! # The session driver
//!
//! A [`Session`] runs the data path once per 12 ms LoLA cycle, always in the same order: the robot's
//! sensors in ([`RobotPort::sense`]), one step of the station's core, the core's commands and datagrams out
//! ([`RobotPort::deliver`]), and what the robot answered ([`RobotPort::take_news`]). What differs between
//! sessions is only where the robot is and what keeps the time:
//!
//! | session                     | robot                              | clock            |
//! |-----------------------------|------------------------------------|------------------|
//! | lockstep (`run`, `trial`…)  | [`LocalRobot`]: simulator + core   | [`VirtualClock`] |
//! | `run --realtime`, UI on sim | [`LocalRobot`]: simulator + core   | [`WallClock`]    |
//! | UI with `--robot`           | [`RemoteRobot`]: the QUIC link     | [`WallClock`]    |
//!
//! A local robot runs the robot core (`robot::executor::Executor`) in this process, as the agent does on
//! a NAO; the simulator replaces only the body. The core's heartbeats go out from this loop in every mode,
//! so a stalled control loop starves the agent's watchdog whatever the network task does.

pub mod clock;
pub mod disturbances;
pub mod hello;
pub mod local;
pub mod lockstep;
pub mod output;
pub mod record;
pub mod remote;
pub mod setup;
pub mod signals;
pub mod topics;
pub mod transforms;

use std::time::Duration;

use control::station::{OperatorEvent, Station, StepOutput, Tick};
use protocol::{AgentEvent, Command, HipCorrection, Reply, RobotIdentity, SensorFrame};
use sim::{GroundTruth, Simulation};

pub use clock::{Clock, VirtualClock, WallClock};
pub use local::{Hold, LocalRobot};
pub use remote::RemoteRobot;

/// The LoLA cycle a session advances by.
pub const CYCLE: Duration = Duration::from_millis(12);

/// A command and what became of it: the robot's reply, or why there was none.
pub type CommandOutcome = (Command, Result<Reply, String>);

/// What the robot reported since the last cycle.
#[derive(Debug, Default)]
pub struct News {
    /// Replies to commands (for a remote robot, possibly to commands of earlier cycles).
    pub outcomes: Vec<CommandOutcome>,
    /// Events the robot reported (falls, watchdog changes, clamps, LoLA faults, gait switches).
    pub agent_events: Vec<AgentEvent>,
    /// Agent events lost because the station fell behind.
    pub missed_agent_events: u64,
}

impl News {
    fn clear(&mut self) {
        self.outcomes.clear();
        self.agent_events.clear();
        self.missed_agent_events = 0;
    }
}

/// Cycles the robot's body ran, as the robot counts them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct BodyCycles {
    /// Cycles completed.
    pub completed: u64,
    /// Cycles that could not run on time.
    pub missed: u64,
}

/// What a session needs of the robot, wherever it is.
pub trait RobotPort {
    /// Bring the robot to `now`. A local robot runs one body cycle and one executor cycle; a remote one
    /// takes the link's newest frame. Returns whether [`RobotPort::frame`] is new since the last call.
    fn sense(&mut self, now: Duration) -> bool;
    /// The newest sensor frame, if any came yet.
    fn frame(&self) -> Option<&SensorFrame>;
    /// Hand the core's commands and datagrams to the robot.
    fn deliver(&mut self, now: Duration, output: &StepOutput);
    /// Add what the robot reported since the last call to `news`.
    fn take_news(&mut self, news: &mut News);
    /// The link's statistics; `None` for a robot in this process.
    fn link_statistics(&self) -> Option<link::LinkStatistics>;
    /// Who the robot says it is, once known.
    fn identity(&self) -> Option<RobotIdentity>;
    /// The simulator, when the robot is simulated in this process: pushes and terrain changes.
    fn simulator(&mut self) -> Option<&mut Simulation>;
    /// The simulator's truth, when there is one: for the operator's display, labels and scoring, never
    /// for a decision.
    fn truth(&self) -> Option<GroundTruth>;
    /// The body's cycle counts, when this process knows them.
    fn body_cycles(&self) -> Option<BodyCycles>;
}

impl<R: RobotPort + ?Sized> RobotPort for Box<R> {
    fn sense(&mut self, now: Duration) -> bool {
        (**self).sense(now)
    }
    fn frame(&self) -> Option<&SensorFrame> {
        (**self).frame()
    }
    fn deliver(&mut self, now: Duration, output: &StepOutput) {
        (**self).deliver(now, output);
    }
    fn take_news(&mut self, news: &mut News) {
        (**self).take_news(news);
    }
    fn link_statistics(&self) -> Option<link::LinkStatistics> {
        (**self).link_statistics()
    }
    fn identity(&self) -> Option<RobotIdentity> {
        (**self).identity()
    }
    fn simulator(&mut self) -> Option<&mut Simulation> {
        (**self).simulator()
    }
    fn truth(&self) -> Option<GroundTruth> {
        (**self).truth()
    }
    fn body_cycles(&self) -> Option<BodyCycles> {
        (**self).body_cycles()
    }
}

/// What one cycle produced, for callers that record, score or display it.
#[derive(Debug)]
pub struct SessionCycle<'a> {
    /// Session time of the cycle.
    pub time: Duration,
    /// The frame the core stepped on: `None` when no new frame came this cycle.
    pub frame: Option<&'a SensorFrame>,
    /// What the core decided.
    pub output: &'a StepOutput,
    /// What the robot reported since the last cycle.
    pub news: &'a News,
    /// The simulator's truth after the cycle, when the robot is simulated here (for display, labels
    /// and scoring only).
    pub truth: Option<GroundTruth>,
}

/// A running session: a robot, a clock and the station's core.
pub struct Session<R, C> {
    robot: R,
    clock: C,
    station: Station,
    output: StepOutput,
    news: News,
    now: Duration,
    begun: bool,
}

impl<R: RobotPort, C: Clock> Session<R, C> {
    /// A session of `station` driving `robot` on `clock`.
    pub fn new(robot: R, clock: C, station: Station) -> Self {
        Session {
            robot,
            clock,
            station,
            output: StepOutput::default(),
            news: News::default(),
            now: Duration::ZERO,
            begun: false,
        }
    }

    /// Run one cycle with the operator's `events` and this cycle's `demonstration` correction. The clock
    /// decides when it starts (a wall clock waits for the cycle's deadline, a virtual one does not).
    pub fn cycle(
        &mut self,
        events: &[OperatorEvent],
        demonstration: Option<HipCorrection>,
    ) -> SessionCycle<'_> {
        self.begin();
        self.step(events, demonstration)
    }

    /// Wait for the next cycle to start and return its time, so that inputs (the pad, the operator's
    /// keys) can be read at that time before [`Session::step`] runs it.
    pub fn begin(&mut self) -> Duration {
        if !self.begun {
            self.now = self.clock.start_cycle();
            self.begun = true;
        }
        self.now
    }

    /// Run the cycle [`Session::begin`] started (starting one if none is): sensors in, one core step,
    /// output delivered, the robot's news taken.
    pub fn step(
        &mut self,
        events: &[OperatorEvent],
        demonstration: Option<HipCorrection>,
    ) -> SessionCycle<'_> {
        self.begin();
        self.begun = false;
        let fresh = self.robot.sense(self.now);
        let tick = Tick {
            time: self.now,
            sensors: if fresh { self.robot.frame() } else { None },
            demonstration,
            events,
        };
        self.station.step(&tick, &mut self.output);
        self.robot.deliver(self.now, &self.output);
        self.news.clear();
        self.robot.take_news(&mut self.news);
        SessionCycle {
            time: self.now,
            frame: if fresh { self.robot.frame() } else { None },
            output: &self.output,
            news: &self.news,
            truth: self.robot.truth(),
        }
    }

    /// The time of the cycle that will run next.
    pub fn next_time(&self) -> Duration {
        self.clock.next()
    }

    /// The time of the latest cycle.
    pub fn now(&self) -> Duration {
        self.now
    }

    /// The station's core.
    pub fn station(&self) -> &Station {
        &self.station
    }

    /// The station's core, for state set outside a tick (the demonstrated foot placement).
    pub fn station_mut(&mut self) -> &mut Station {
        &mut self.station
    }

    /// The robot.
    pub fn robot(&self) -> &R {
        &self.robot
    }

    /// The robot, for simulator requests.
    pub fn robot_mut(&mut self) -> &mut R {
        &mut self.robot
    }

    /// The clock (for its lateness counts).
    pub fn clock(&self) -> &C {
        &self.clock
    }

    /// The core's latest output.
    pub fn output(&self) -> &StepOutput {
        &self.output
    }

    /// What the robot reported in the latest cycle.
    pub fn news(&self) -> &News {
        &self.news
    }
}
