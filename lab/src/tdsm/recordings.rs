//! Reading `station tdsm`'s input: every MCAP log of a directory as one labelled data set.
//!
//! Frames come from the sensor topic. Labels come, in this order of precedence, from `--label` (one terrain
//! for the whole log), from the simulator's ground truth joined by frame sequence (the terrain under the
//! stance foot where the log records it, else under the torso), or from the operator's
//! terrain labels (`OperatorEvent::LabelTerrain`, the UI's label key), which hold from the frame after the
//! step that carried them until the next label; frames under no label are left out. A log whose station
//! configuration carries the robot's IMU calibration has it taken out of every frame, as the station
//! takes it out online.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use control::tdsm::{Dataset, FeatureSpec, Terrain};
use protocol::SensorFrame;

use super::TerrainArgument;
use crate::progress::Progress;
use control::station::OperatorEvent;

use session::topics::{GroundTruthRecord, StepInputRecord, TerrainLabel, Topics};

/// An error for the command's caller to print.
type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// Every `.mcap` in `directory`, sorted by name (one data set each).
pub(super) fn list_logs(directory: &Path) -> Result<Vec<PathBuf>, BoxError> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(directory)
        .map_err(|error| format!("{}: cannot list the directory: {error}", directory.display()))?
        .filter_map(|entry| entry.ok().map(|entry| entry.path()))
        .filter(|path| path.extension().is_some_and(|extension| extension == "mcap"))
        .collect();
    paths.sort();
    if paths.is_empty() {
        return Err(format!("{}: no .mcap logs in the directory", directory.display()).into());
    }
    Ok(paths)
}

/// Read every `.mcap` in `directory` (sorted by name, one data set each) into labelled windows, one tick
/// of `progress` per log.
pub(super) fn load_dataset(
    directory: &Path,
    spec: &FeatureSpec,
    label: Option<TerrainArgument>,
    progress: &Progress,
) -> Result<(Dataset, Vec<String>), BoxError> {
    let paths = list_logs(directory)?;
    let mut dataset = Dataset::new(spec.clone())?;
    let mut sources = Vec::new();
    for (set, path) in paths.iter().enumerate() {
        let frames = read_labelled_frames(path, label)?;
        let set = u32::try_from(set).map_err(|_| "too many logs")?;
        dataset.add_recording(set, frames.iter().map(|(frame, terrain)| (frame, *terrain)))?;
        let name = path
            .file_name()
            .map_or_else(String::new, |name| name.to_string_lossy().into_owned());
        progress.tick(format!("read {name}"));
        sources.push(name);
    }
    if dataset.windows.is_empty() {
        return Err(format!(
            "{}: the logs gave no phase windows (phases skipped: {}); were the robots walking?",
            directory.display(),
            dataset.skipped
        )
        .into());
    }
    Ok((dataset, sources))
}

/// One log's sensor frames, each with its ground truth (or `label`). Frames before the first label are
/// dropped.
fn read_labelled_frames(
    path: &Path,
    label: Option<TerrainArgument>,
) -> Result<Vec<(SensorFrame, Terrain)>, BoxError> {
    let topics = Topics::default();
    let mut index = logs::reader::LogIndex::open(path)?;
    let mut frames = Vec::new();
    let mut truth: HashMap<u64, Terrain> = HashMap::new();
    let mut operator_labels = OperatorLabels::default();
    let mut imu = None;
    for message in index.replay() {
        let message = message?;
        if *message.topic == *topics.sensors.name() {
            frames.push(message.decode::<SensorFrame>()?);
        } else if *message.topic == *topics.config.name() {
            let config: control::station::StationConfig = message.decode()?;
            if let Some(calibration) = config.imu_calibration {
                calibration
                    .validate()
                    .map_err(|error| format!("{}: `{}`: {error}", path.display(), topics.config.name()))?;
                imu = Some(calibration);
            }
        } else if label.is_none() && *message.topic == *topics.ground_truth.name() {
            let record: GroundTruthRecord = message.decode()?;
            // Label by the stance foot where the log has it, as online recognition is scored, so a
            // set walked over a slope's edge is labelled at the edge the scoring uses.
            let label = record.stance_terrain.unwrap_or(record.terrain);
            truth.insert(record.sequence, terrain_of_label(label));
        } else if label.is_none() && *message.topic == *topics.inputs.name() {
            operator_labels.observe(&message.decode::<StepInputRecord>()?);
        }
    }
    // The station recognises with the robot's IMU offsets taken out; so does training.
    if let Some(calibration) = imu {
        for frame in &mut frames {
            *frame = calibration.correct_frame(frame);
        }
    }
    let fixed = label.map(|label| match label {
        TerrainArgument::Uphill => Terrain::Uphill,
        TerrainArgument::Flat => Terrain::Flat,
        TerrainArgument::Downhill => Terrain::Downhill,
    });
    if let Some(terrain) = fixed {
        return Ok(frames.into_iter().map(|frame| (frame, terrain)).collect());
    }
    if !truth.is_empty() {
        let mut current = None;
        let mut labelled = Vec::with_capacity(frames.len());
        for frame in frames {
            current = truth.get(&frame.sequence).copied().or(current);
            if let Some(terrain) = current {
                labelled.push((frame, terrain));
            }
        }
        return Ok(labelled);
    }
    if operator_labels.changes.is_empty() {
        return Err(format!(
            "{}: nothing labels the frames: no `{}` messages and no operator terrain labels on `{}`; label \
             the ground with the UI's label key while recording, or give --label",
            path.display(),
            topics.ground_truth.name(),
            topics.inputs.name()
        )
        .into());
    }
    Ok(frames
        .into_iter()
        .filter_map(|frame| operator_labels.at(frame.sequence).map(|terrain| (frame, terrain)))
        .collect())
}

/// The operator's terrain labels of one log, as the sensor sequence each took effect after.
#[derive(Debug, Default)]
struct OperatorLabels {
    /// (last frame sequence the step had seen, the label from the next frame on), in log order.
    changes: Vec<(Option<u64>, Option<Terrain>)>,
    last_sequence: Option<u64>,
}

impl OperatorLabels {
    fn observe(&mut self, inputs: &StepInputRecord) {
        self.last_sequence = inputs.sensor_sequence.or(self.last_sequence);
        for event in &inputs.events {
            if let OperatorEvent::LabelTerrain(label) = event {
                self.changes.push((self.last_sequence, *label));
            }
        }
    }

    /// The label in force for a frame: the newest change made after a step that had seen an earlier frame.
    fn at(&self, sequence: u64) -> Option<Terrain> {
        self.changes
            .iter()
            .rev()
            .find(|(seen, _)| seen.is_none_or(|seen| seen < sequence))
            .and_then(|(_, label)| *label)
    }
}

fn terrain_of_label(label: TerrainLabel) -> Terrain {
    match label {
        TerrainLabel::Uphill => Terrain::Uphill,
        TerrainLabel::Flat => Terrain::Flat,
        TerrainLabel::Downhill => Terrain::Downhill,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn inputs(sensor_sequence: Option<u64>, events: Vec<OperatorEvent>) -> StepInputRecord {
        StepInputRecord {
            time_ns: 0,
            sensor_sequence,
            demonstration: None,
            events,
        }
    }

    #[test]
    fn operator_labels_hold_from_the_next_frame_until_changed_or_cleared() {
        let mut labels = OperatorLabels::default();
        labels.observe(&inputs(None, vec![OperatorEvent::Arm]));
        labels.observe(&inputs(Some(3), vec![]));
        labels.observe(&inputs(
            None,
            vec![OperatorEvent::LabelTerrain(Some(Terrain::Uphill))],
        ));
        labels.observe(&inputs(
            Some(9),
            vec![OperatorEvent::LabelTerrain(Some(Terrain::Flat))],
        ));
        labels.observe(&inputs(Some(20), vec![OperatorEvent::LabelTerrain(None)]));
        assert_eq!(labels.at(3), None, "before any label");
        assert_eq!(labels.at(4), Some(Terrain::Uphill));
        assert_eq!(labels.at(9), Some(Terrain::Uphill));
        assert_eq!(labels.at(10), Some(Terrain::Flat));
        assert_eq!(labels.at(20), Some(Terrain::Flat));
        assert_eq!(labels.at(21), None, "cleared");
    }

    #[test]
    fn a_label_before_the_first_frame_covers_it() {
        let mut labels = OperatorLabels::default();
        labels.observe(&inputs(
            None,
            vec![OperatorEvent::LabelTerrain(Some(Terrain::Downhill))],
        ));
        assert_eq!(labels.at(0), Some(Terrain::Downhill));
    }
}
