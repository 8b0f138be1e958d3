//! The simulator as a body: the rigid-body NAO of the `sim` crate, stepped one 12 ms cycle per write and
//! paced by the agent's body loop. This is what `agent --body sim` and the station's loopback default run.
//!
//! A [`SimHandle`] lets the process that owns the agent (the station's loopback session) push the robot or
//! change the terrain between cycles; a real robot has no such handle, which is why only the simulator
//! offers those keys.

use std::sync::{Arc, Mutex};
use std::time::Duration;

use protocol::{Actuation, BodySensors};
use sim::{Course, GroundTruth, SimConfig, SimError, Simulation};

use super::{Body, BodyError, Pacing, made_up_identity};

/// Something to do to the simulation before its next cycle.
#[derive(Debug, Clone, PartialEq)]
pub enum SimRequest {
    /// A push on the torso, N·s in the world frame.
    Push([f64; 3]),
    /// Put a new terrain course under the robot.
    SetCourse(Course),
    /// Start over from the initial pose.
    Reset,
}

#[derive(Debug, Default)]
struct Shared {
    requests: Vec<SimRequest>,
    truth: Option<GroundTruth>,
}

/// A handle on a running simulator body: requests in, ground truth out.
#[derive(Debug, Clone, Default)]
pub struct SimHandle {
    shared: Arc<Mutex<Shared>>,
}

impl SimHandle {
    /// Queue a request for the next cycle.
    pub fn request(&self, request: SimRequest) {
        if let Ok(mut shared) = self.shared.lock() {
            shared.requests.push(request);
        }
    }

    /// The simulator's truth after its latest cycle (for the operator's display only; never for control).
    pub fn ground_truth(&self) -> Option<GroundTruth> {
        self.shared.lock().ok().and_then(|shared| shared.truth)
    }
}

/// The simulator body.
pub struct SimBody {
    simulation: Simulation,
    pending: Actuation,
    handle: SimHandle,
    held: bool,
}

impl SimBody {
    /// Build the simulation. The first cycle holds the simulator's own stand until the agent writes.
    pub fn new(config: SimConfig) -> Result<Self, SimError> {
        Ok(SimBody {
            simulation: Simulation::new(config)?,
            pending: sim::stand_actuation(),
            handle: SimHandle::default(),
            held: true,
        })
    }

    /// A handle for pushes, terrain changes and ground truth.
    pub fn handle(&self) -> SimHandle {
        self.handle.clone()
    }
}

impl Body for SimBody {
    fn read(&mut self) -> Result<BodySensors, BodyError> {
        let requests = match self.handle.shared.lock() {
            Ok(mut shared) => std::mem::take(&mut shared.requests),
            Err(_) => Vec::new(),
        };
        for request in requests {
            match request {
                SimRequest::Push(impulse) => self.simulation.push(impulse),
                SimRequest::SetCourse(course) => self.simulation.set_course(course),
                SimRequest::Reset => {
                    self.simulation.reset();
                    self.held = true;
                    self.pending = sim::stand_actuation();
                }
            }
        }
        let sensors = self.simulation.step(&self.pending);
        if let Ok(mut shared) = self.handle.shared.lock() {
            shared.truth = Some(self.simulation.ground_truth());
        }
        Ok(sensors)
    }

    fn write(&mut self, actuation: &Actuation, _leds: &protocol::lola::Leds) -> Result<(), BodyError> {
        // The simulated robot spawns standing. Until the agent first stiffens its legs (the operator arms),
        // it is held in that pose, as an operator holds a NAO they have just put down; a relaxed agent at
        // start-up would otherwise drop it before anyone could arm.
        self.held &= !actuation.legs_stiff();
        if !self.held {
            self.pending = *actuation;
        }
        Ok(())
    }

    fn pacing(&self) -> Pacing {
        Pacing::Clocked(Duration::from_millis(12))
    }

    fn name(&self) -> &'static str {
        "simulator"
    }

    fn identity(&self) -> Option<protocol::RobotIdentity> {
        Some(made_up_identity(protocol::BodyKind::Simulator, "SIM"))
    }
}
