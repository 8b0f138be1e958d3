//! Making a walk-cycle file from a gait: run the walk engine open-loop at the body cycle, log its
//! commands with their phases, and extract the mean cycle. Open-loop commands do not depend on the body,
//! so this equals extracting from a lockstep simulator log or from a robot running the same gait.

use std::time::Duration;

use control::walk::{
    CommandSample, ExtractionError, ExtractionSettings, WalkEngine, WalkError, extract_walk_cycle,
};
use protocol::{GaitParameters, GaitTag, WalkProgram};

use super::WalkCycleFile;

/// Why a gait could not be recorded.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RecordError {
    /// The engine refused the gait.
    #[error("recording gait: {0}")]
    Walk(#[from] WalkError),
    /// The log had no usable periods.
    #[error("recording gait: {0}")]
    Extraction(#[from] ExtractionError),
}

/// Run `parameters` for `duration` at `body_cycle`, skip the first `skip_periods` periods (the start-up
/// blend), and extract a cycle of `settings.timesteps` timesteps.
pub fn record_gait(
    tag: GaitTag,
    parameters: GaitParameters,
    duration: Duration,
    body_cycle: Duration,
    skip_periods: u64,
    settings: &ExtractionSettings,
) -> Result<WalkCycleFile, RecordError> {
    let mut engine = WalkEngine::new();
    engine.set_program(WalkProgram::Gait { tag, parameters })?;
    let mut samples = Vec::new();
    let mut time = Duration::ZERO;
    while time < duration && !body_cycle.is_zero() {
        time += body_cycle;
        let output = engine.step(body_cycle);
        if let Some(phase) = output.phase.filter(|phase| phase.cycle >= skip_periods) {
            samples.push(CommandSample {
                time,
                phase,
                commanded: output.legs.map(|value| value as f32),
            });
        }
    }
    let extraction = extract_walk_cycle(&samples, settings)?;
    Ok(WalkCycleFile {
        gait: tag,
        source: format!(
            "WalkEngine open-loop commands: {tag:?} gait, {:.0} s at a {} ms body cycle, first {skip_periods} periods skipped",
            duration.as_secs_f64(),
            body_cycle.as_millis()
        ),
        cycles_used: u32::try_from(extraction.cycles_used).unwrap_or(u32::MAX),
        cycles_dropped: u32::try_from(extraction.cycles_dropped).unwrap_or(u32::MAX),
        cycle: extraction.cycle,
    })
}
