//! The simulated live session the measurement records: the topics, rates and about the sizes of a live
//! loopback session, on simulated time.

use protocol::{Joints, SensorFrame};
use schemars::JsonSchema;
use serde::Serialize;

/// The live loop's period (83.3 Hz).
const STEP_NS: u64 = 12_000_000;
/// The recorder's default flush interval: one chunk per 0.5 s.
const CHUNK_NS: u64 = 500_000_000;
const SECOND_NS: u64 = 1_000_000_000;
/// 2026-01-01, so every time passes the recorder's epoch check.
pub(crate) const START_UNIX_NS: u64 = logs::FIXED_EPOCH_UNIX_NS;

/// `/sim/ground_truth` stand-in.
#[derive(Serialize, JsonSchema)]
pub(crate) struct Truth {
    time_s: f64,
    distance_m: f64,
    segment: usize,
    terrain: String,
    slope_deg: f64,
    torso_roll: f64,
    torso_pitch: f64,
    fallen: bool,
    sequence: u64,
    pushes: u32,
}

/// `/station/inputs` stand-in.
#[derive(Serialize, JsonSchema)]
pub(crate) struct StepInput {
    time_ns: u64,
    sensor_sequence: Option<u64>,
    events: Vec<String>,
}

/// `/station/outputs` stand-in.
#[derive(Serialize, JsonSchema)]
pub(crate) struct StepOutput {
    time_ns: u64,
    hip_pitch: Joints<f32>,
    walking: bool,
    gait: String,
}

/// `/link/statistics` and `/pad/samples` stand-in.
#[derive(Serialize, JsonSchema)]
pub(crate) struct Health {
    time_ns: u64,
    state: String,
    round_trip_p99_ms: f64,
    loss: f64,
}

/// One simulated session's messages, step by step.
pub(crate) struct Session {
    step: u64,
}

/// What one step writes: every topic's message if it is due, plus whether a chunk ends after it.
pub(crate) struct StepMessages {
    pub(crate) time_ns: u64,
    pub(crate) sensors: SensorFrame,
    pub(crate) truth: Truth,
    pub(crate) input: StepInput,
    pub(crate) output: StepOutput,
    pub(crate) health: Option<Health>,
    pub(crate) event: Option<String>,
    pub(crate) chunk_ends: bool,
}

impl Session {
    /// A new session at time zero.
    pub(crate) fn new() -> Self {
        Session { step: 0 }
    }

    /// The next step's messages.
    pub(crate) fn next(&mut self) -> StepMessages {
        let step = self.step;
        self.step += 1;
        let time_ns = step * STEP_NS;
        let angle = (time_ns as f64 / SECOND_NS as f64).sin();
        let sensors = SensorFrame {
            sequence: step,
            robot_time_ns: time_ns,
            position: Joints::splat(angle as f32),
            current: Joints::splat((angle * 0.3) as f32),
            temperature: Joints::splat(40.0 + step as f32 % 7.0),
            ..SensorFrame::default()
        };
        let crosses = |period: u64| time_ns / period != (time_ns + STEP_NS) / period;
        StepMessages {
            time_ns,
            sensors,
            truth: Truth {
                time_s: time_ns as f64 * 1e-9,
                distance_m: angle * 0.01,
                segment: 0,
                terrain: "flat".into(),
                slope_deg: 0.0,
                torso_roll: angle * 0.02,
                torso_pitch: angle * 0.03,
                fallen: false,
                sequence: step,
                pushes: (step / 500) as u32,
            },
            input: StepInput {
                time_ns,
                sensor_sequence: Some(step),
                events: Vec::new(),
            },
            output: StepOutput {
                time_ns,
                hip_pitch: Joints::splat((angle * 0.1) as f32),
                walking: true,
                gait: "flat".into(),
            },
            health: (time_ns % SECOND_NS < STEP_NS).then(|| Health {
                time_ns,
                state: "up".into(),
                round_trip_p99_ms: 0.3 + angle * 0.01,
                loss: 0.0,
            }),
            event: (time_ns % (60 * SECOND_NS) < STEP_NS).then(|| format!("minute {}", step / 5000)),
            chunk_ends: crosses(CHUNK_NS),
        }
    }
}

/// A message that can write itself as JSON: one closure serializes any of the stand-ins.
pub(crate) trait Json {
    fn write_json(&self, buffer: &mut Vec<u8>) -> Result<(), serde_json::Error>;
}

impl<T: Serialize> Json for T {
    fn write_json(&self, buffer: &mut Vec<u8>) -> Result<(), serde_json::Error> {
        serde_json::to_writer(buffer, self)
    }
}
