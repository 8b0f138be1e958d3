//! Replay: feed a log's recorded inputs through the current core and compare every recomputed output with
//! the recorded one. Equal code gives zero divergences; a change in the core shows up as the first step
//! whose decisions differ.

use std::path::Path;
use std::time::Duration;

use control::station::{Station, StationConfig, StepOutput, Tick};
use logs::{LogIndex, LogsError};
use protocol::SensorFrame;

use crate::topics::{StepInputRecord, StepOutputRecord, Topics};

/// What a replay found.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize)]
pub struct ReplayReport {
    /// Steps recomputed.
    pub steps: u64,
    /// Steps whose recomputed output differed from the recorded one.
    pub divergences: u64,
    /// Recorded outputs with no recorded input (or the reverse).
    pub unmatched: u64,
    /// The first divergence, described.
    pub first_divergence: Option<String>,
}

/// Why a log cannot be replayed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// Reading the log failed.
    #[error(transparent)]
    Logs(#[from] LogsError),
    /// The log has no `/station/config` message, so the core cannot be rebuilt.
    #[error("{0}: no /station/config message: the log was not recorded by a replayable session")]
    NoConfig(String),
}

/// Replay `path` through the current core and compare.
pub fn verify(path: &Path) -> Result<ReplayReport, ReplayError> {
    verify_with(path, None)
}

/// Replay with the recorded configuration, or with `config` instead (to see how another configuration
/// would have decided on the same inputs).
pub fn verify_with(path: &Path, config: Option<StationConfig>) -> Result<ReplayReport, ReplayError> {
    let topics = Topics::default();
    let mut index = LogIndex::open(path)?;
    let mut station: Option<Station> = None;
    let mut latest_frame: Option<SensorFrame> = None;
    let mut pending: Option<StepOutputRecord> = None;
    let mut report = ReplayReport::default();
    let mut output = StepOutput::default();
    for message in index.replay() {
        let message = message?;
        let topic = &*message.topic;
        if topic == topics.config.name() {
            let recorded = message.decode::<StationConfig>()?;
            station = Some(Station::new(config.clone().unwrap_or(recorded)));
        } else if topic == topics.sensors.name() {
            latest_frame = Some(message.decode()?);
        } else if topic == topics.inputs.name() {
            let Some(station) = station.as_mut() else {
                return Err(ReplayError::NoConfig(path.display().to_string()));
            };
            let input: StepInputRecord = message.decode()?;
            let frame = latest_frame.filter(|frame| Some(frame.sequence) == input.sensor_sequence);
            if input.sensor_sequence.is_some() && frame.is_none() {
                report.unmatched += 1;
            }
            let tick = Tick {
                time: Duration::from_nanos(input.time_ns),
                sensors: frame.as_ref(),
                demonstration: input.demonstration,
                events: &input.events,
            };
            station.step(&tick, &mut output);
            if pending
                .replace(StepOutputRecord::from_output(input.time_ns, &output))
                .is_some()
            {
                report.unmatched += 1;
            }
            report.steps += 1;
        } else if topic == topics.outputs.name() {
            let recorded: StepOutputRecord = message.decode()?;
            match pending.take() {
                Some(recomputed) if recomputed == recorded => {}
                Some(recomputed) => {
                    report.divergences += 1;
                    if report.first_divergence.is_none() {
                        report.first_divergence = Some(format!(
                            "step at {:.3} s: recorded {}, recomputed {}",
                            Duration::from_nanos(recorded.time_ns).as_secs_f64(),
                            as_json(&recorded),
                            as_json(&recomputed)
                        ));
                    }
                }
                None => report.unmatched += 1,
            }
        }
    }
    if station.is_none() {
        return Err(ReplayError::NoConfig(path.display().to_string()));
    }
    Ok(report)
}

/// A record as JSON, the form the log's own tools print (`station logs export`), for a divergence report.
fn as_json(record: &StepOutputRecord) -> String {
    serde_json::to_string(record).unwrap_or_else(|error| format!("(not printable: {error})"))
}
