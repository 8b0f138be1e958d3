//! Reading `station tdsm`'s input: every MCAP log of a directory as one labelled data set.
//!
//! Frames come from the sensor topic; labels from the simulator's ground truth joined by frame sequence,
//! or from `--label` for logs recorded on a real robot.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use control::tdsm::{Dataset, FeatureSpec, Terrain};
use protocol::SensorFrame;

use super::TerrainArgument;
use crate::topics::{GroundTruthRecord, TerrainLabel, Topics};

/// An error for the command's caller to print.
type BoxError = Box<dyn std::error::Error + Send + Sync>;

/// Read every `.mcap` in `directory` (sorted by name, one data set each) into labelled windows.
pub(super) fn load_dataset(
    directory: &Path,
    spec: &FeatureSpec,
    label: Option<TerrainArgument>,
) -> Result<(Dataset, Vec<String>), BoxError> {
    let mut paths: Vec<PathBuf> = std::fs::read_dir(directory)
        .map_err(|error| format!("{}: cannot list the directory: {error}", directory.display()))?
        .filter_map(|entry| entry.ok().map(|entry| entry.path()))
        .filter(|path| path.extension().is_some_and(|extension| extension == "mcap"))
        .collect();
    paths.sort();
    if paths.is_empty() {
        return Err(format!("{}: no .mcap logs in the directory", directory.display()).into());
    }
    let mut dataset = Dataset::new(spec.clone())?;
    let mut sources = Vec::new();
    for (set, path) in paths.iter().enumerate() {
        let frames = read_labelled_frames(path, label)?;
        let set = u32::try_from(set).map_err(|_| "too many logs")?;
        dataset.add_recording(set, frames.iter().map(|(frame, terrain)| (frame, *terrain)))?;
        sources.push(
            path.file_name()
                .map_or_else(String::new, |name| name.to_string_lossy().into_owned()),
        );
    }
    if dataset.windows.is_empty() {
        return Err(format!(
            "{}: the logs gave no phase windows (skipped: {:?}); were the robots walking?",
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
    for message in index.replay() {
        let message = message?;
        if *message.topic == *topics.sensors.name() {
            frames.push(message.decode::<SensorFrame>()?);
        } else if label.is_none() && *message.topic == *topics.ground_truth.name() {
            let record: GroundTruthRecord = message.decode()?;
            truth.insert(record.sequence, terrain_of_label(record.terrain));
        }
    }
    let fixed = label.map(|label| match label {
        TerrainArgument::Uphill => Terrain::Uphill,
        TerrainArgument::Flat => Terrain::Flat,
        TerrainArgument::Downhill => Terrain::Downhill,
    });
    if fixed.is_none() && truth.is_empty() {
        return Err(format!(
            "{}: no `{}` messages to label the frames; give --label for logs without ground truth",
            path.display(),
            topics.ground_truth.name()
        )
        .into());
    }
    let mut current = fixed;
    let mut labelled = Vec::with_capacity(frames.len());
    for frame in frames {
        if fixed.is_none() {
            current = truth.get(&frame.sequence).copied().or(current);
        }
        if let Some(terrain) = current {
            labelled.push((frame, terrain));
        }
    }
    Ok(labelled)
}

fn terrain_of_label(label: TerrainLabel) -> Terrain {
    match label {
        TerrainLabel::Uphill => Terrain::Uphill,
        TerrainLabel::Flat => Terrain::Flat,
        TerrainLabel::Downhill => Terrain::Downhill,
    }
}
