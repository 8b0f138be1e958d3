//! The station's decision core: one pure step from inputs (time, the latest sensor frame, the operator's
//! actions, a demonstration correction) to outputs (commands for the agent's reliable stream, datagrams,
//! and telemetry for the log and the UI).
//!
//! The same `Station` runs live, in lockstep and in replay, which is why it never reads a clock or a socket:
//! time is `Tick::time`, and everything it emits goes into a caller-owned `StepOutput` whose buffers are
//! reused, so a steady-state step allocates nothing.

mod io;
mod step;
mod terrain;

pub use io::{OperatorEvent, StepOutput, SwitchCause, Telemetry, Tick};
pub use step::{GaitChoices, GaitMode, Station, StationConfig, WalkSource};
pub use terrain::{Recognition, TerrainEstimate, TerrainSetup, gait_for};

#[cfg(test)]
mod tests;
