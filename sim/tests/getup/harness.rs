//! Getting up with the robot core in the loop: the simulator (actuated arms) and
//! `robot::executor::Executor` in lockstep on a virtual clock, with the handshake and heartbeats a station
//! sends. The robot starts lying on its front or back (or falls there from a push), lies relaxed, is
//! armed, and the operator sends `GetUp`. Success is scored on ground truth only: torso upright and
//! standing 2 s after the motion ended. Shared by `sim/tests/getting_up.rs` and `sim/examples/getup.rs`.

use std::time::Duration;

use protocol::{
    AgentEvent, AgentMessage, Command, CommandEnvelope, GetUpEvent, StationDatagram, StationMessage,
};
use robot::executor::getup::GetUpConfig;
use robot::executor::{Executor, ExecutorConfig};
use sim::{DisturbanceConfig, SimConfig, Simulation, StartPose};

const CYCLE: Duration = Duration::from_millis(12);

/// Largest true torso tilt that counts as upright, rad.
pub const UPRIGHT_TILT: f64 = 0.35;
/// Lowest true torso height above the ground that counts as standing, m.
pub const STANDING_HEIGHT: f64 = 0.24;

/// How the robot comes to lie before the get-up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Lying {
    /// Laid flat by the simulator on this side.
    Laid(StartPose),
    /// Standing armed, then pushed forward (`true`) or backward with this impulse, N·s; falls with fall
    /// protection and lies where it lands.
    // Only the example pushes; the test lays the robot down.
    #[allow(dead_code)]
    Pushed { forward: bool, impulse: f64 },
}

/// What one try did.
#[derive(Debug, Clone, PartialEq)]
pub struct GetUpOutcome {
    /// The reply to `GetUp`: `None` if acknowledged, the refusal otherwise.
    pub refused: Option<String>,
    /// The side the executor chose.
    pub side: Option<protocol::LyingSide>,
    /// When the motion finished (s after `GetUp`), if it did.
    pub finished: Option<f64>,
    /// Why it stopped, if it was aborted.
    pub aborted: Option<String>,
    /// True torso tilt and height 2 s after the motion ended (finished or aborted), rad and m.
    pub final_tilt: f64,
    /// See `final_tilt`.
    pub final_height: f64,
    /// The largest stiffness the executor commanded in the last cycle (0 once relaxed).
    pub final_stiffness: f32,
    /// Largest true tilt from the finish to the end, rad.
    pub tilt_after_finish: f64,
    /// The true torso tilt at the end of each keyframe (for tuning), rad.
    pub phase_tilts: Vec<(String, f64)>,
    /// Every 96 ms from the `GetUp` on (for tuning).
    pub trace: Vec<TraceRow>,
}

/// One line of a tuning trace: ground truth beside what the robot senses.
#[derive(Debug, Clone, PartialEq)]
pub struct TraceRow {
    /// s after `GetUp`.
    pub time: f64,
    /// The phase running.
    pub phase: String,
    /// True torso pitch and roll, rad.
    pub pitch: f64,
    /// See `pitch`.
    pub roll: f64,
    /// The IMU's fused pitch, rad (what the robot balances on).
    pub imu_pitch: f32,
    /// How far the true torso has turned about its long axis from lying on its back, rad: 0 chest up,
    /// +π/2 on its left side, ±π chest down (for tuning a roll, where the Euler roll is ill-defined).
    pub turn: f64,
    /// True torso origin above the ground, m.
    pub height: f64,
    /// Centre of mass ahead of the soles' midpoint, m.
    pub com_ahead: f64,
    /// The FSRs' total load, left and right foot, kg.
    pub fsr: [f32; 2],
    /// The left foot's four FSRs (front-left, front-right, rear-left, rear-right), kg: where the sole
    /// bears.
    pub left_fsr: [f32; 4],
}

impl GetUpOutcome {
    /// Upright and standing 2 s after the motion finished.
    pub fn stood(&self) -> bool {
        self.finished.is_some()
            && self.final_tilt < UPRIGHT_TILT
            && self.final_height > STANDING_HEIGHT
            && self.tilt_after_finish < 2.0 * UPRIGHT_TILT
    }
}

struct Operator {
    executor: Executor,
    next_id: u64,
    sequence: u64,
}

impl Operator {
    fn command(&mut self, now: Duration, command: Command) -> Option<String> {
        let envelope = CommandEnvelope {
            id: self.next_id,
            command,
            expires_at_robot_ns: CommandEnvelope::NEVER_EXPIRES,
        };
        self.next_id += 1;
        match self
            .executor
            .handle_message(now, StationMessage::Command(envelope))
        {
            AgentMessage::Reply(protocol::Reply::Ack { .. }) => None,
            AgentMessage::Reply(protocol::Reply::Nack { reason, .. }) => Some(reason.to_string()),
            _ => Some("no reply".to_owned()),
        }
    }

    fn keep_alive(&mut self, now: Duration) {
        self.sequence += 1;
        self.executor.handle_datagram(
            now,
            StationDatagram::Heartbeat {
                sequence: self.sequence,
                station_time_ns: 0,
            },
        );
    }
}

/// One try with `seed`, the robot lying as `lying`, the motions of `getup`.
pub fn run(seed: u64, lying: Lying, getup: GetUpConfig) -> Option<GetUpOutcome> {
    let start = match lying {
        Lying::Laid(start) => start,
        Lying::Pushed { .. } => StartPose::Standing,
    };
    let config = SimConfig {
        seed,
        // Actuation noise and backlash as `sim lola` has them, but nobody pushes a lying robot.
        disturbances: DisturbanceConfig {
            push_rate: 0.0,
            ..DisturbanceConfig::default()
        },
        arms: sim::ArmModel::Actuated,
        start,
        ..SimConfig::default()
    };
    let mut simulation = Simulation::new(config).ok()?;
    let mut executor = Executor::new(ExecutorConfig {
        getup,
        ..ExecutorConfig::default()
    });
    let hello = executor.hello().clone();
    executor.handle_message(Duration::ZERO, StationMessage::Hello(hello));
    let mut operator = Operator {
        executor,
        next_id: 1,
        sequence: 0,
    };
    let mut now = Duration::ZERO;
    let mut sensors = simulation.step(&sim::start_actuation(start));
    let (settle_cycles, push_cycle) = match lying {
        Lying::Laid(_) => (125, None),
        // Stand 1 s, push, lie 3 s.
        Lying::Pushed { .. } => (83 + 250, Some(83)),
    };
    let getup_cycle = settle_cycles;
    let mut outcome = GetUpOutcome {
        refused: None,
        side: None,
        finished: None,
        aborted: None,
        final_tilt: f64::NAN,
        final_height: f64::NAN,
        final_stiffness: f32::NAN,
        tilt_after_finish: 0.0,
        phase_tilts: Vec::new(),
        trace: Vec::new(),
    };
    let mut ended: Option<u64> = None;
    let mut phase: Option<&'static str> = None;
    let limit = getup_cycle + 15 * 83;
    for cycle in 0..limit {
        if cycle % 8 == 0 {
            operator.keep_alive(now);
        }
        if cycle == 0 && push_cycle.is_some() {
            operator.command(now, Command::Arm);
        }
        if let (Some(push), Lying::Pushed { forward, impulse }) = (push_cycle, lying)
            && cycle == push
        {
            let sign = if forward { 1.0 } else { -1.0 };
            simulation.push([sign * impulse, 0.0, 0.0]);
        }
        if cycle == getup_cycle {
            if let Some(refusal) = operator.command(now, Command::Arm) {
                outcome.refused = Some(format!("Arm: {refusal}"));
                break;
            }
            // Arming a lying robot leaves it relaxed; give the still watch a moment.
            outcome.refused = operator.command(now, Command::GetUp);
            if outcome.refused.is_some() {
                break;
            }
            outcome.side = operator.executor.getting_up().map(|motion| motion.side());
        }
        let output = operator.executor.cycle(now, &sensors);
        let current = operator.executor.getting_up().and_then(|motion| motion.phase());
        if current != phase {
            if let Some(name) = phase {
                outcome
                    .phase_tilts
                    .push((name.to_owned(), simulation.ground_truth().torso.tilt()));
            }
            phase = current;
        }
        for event in &output.events {
            if let AgentEvent::GetUp(event) = event {
                match event {
                    GetUpEvent::Finished => {
                        outcome.finished = Some((cycle - getup_cycle) as f64 * CYCLE.as_secs_f64());
                        ended = Some(cycle);
                    }
                    GetUpEvent::Aborted(reason) => {
                        outcome.aborted = Some(reason.clone());
                        ended = Some(cycle);
                    }
                    GetUpEvent::Started(_) => {}
                }
            }
        }
        outcome.final_stiffness = output
            .actuation
            .stiffness
            .to_lola_array()
            .iter()
            .fold(0.0, |a, b| a.max(*b));
        sensors = simulation.step(&output.actuation);
        now += CYCLE;
        if cycle >= getup_cycle && (cycle - getup_cycle) % 8 == 0 {
            let truth = simulation.ground_truth();
            outcome.trace.push(TraceRow {
                time: (cycle - getup_cycle) as f64 * CYCLE.as_secs_f64(),
                phase: current.unwrap_or("-").to_owned(),
                pitch: truth.torso.pitch,
                roll: truth.torso.roll,
                imu_pitch: sensors.imu.angles.pitch,
                turn: (-truth.torso.roll.sin() * truth.torso.pitch.cos()).atan2(-truth.torso.pitch.sin()),
                height: truth.torso_height,
                com_ahead: simulation.centre_of_mass_over_soles(),
                fsr: [sensors.fsr.left.total(), sensors.fsr.right.total()],
                left_fsr: {
                    let left = sensors.fsr.left;
                    [left.front_left, left.front_right, left.rear_left, left.rear_right]
                },
            });
        }
        if let Some(end) = ended {
            let truth = simulation.ground_truth();
            if outcome.finished.is_some() {
                outcome.tilt_after_finish = outcome.tilt_after_finish.max(truth.torso.tilt());
            }
            if cycle >= end + 167 {
                break;
            }
        }
    }
    let truth = simulation.ground_truth();
    outcome.final_tilt = truth.torso.tilt();
    outcome.final_height = truth.torso_height;
    Some(outcome)
}
