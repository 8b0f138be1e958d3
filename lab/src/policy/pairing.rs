//! Pairing recorded demonstration corrections with the sensor readings they answer, for
//! `station policy learn`.
//!
//! Every frame's IMU is smoothed in sequence order exactly as the agent's executor smooths it (running mean
//! of 5), so the learned table is indexed by the signal it will see at run time. A correction is paired with
//! the smoothed reading of its own frame (the paper's in-sync recording) or, with a reaction lag, with the
//! reading `lag` earlier: the one the operator was answering. A human reacts some 200–300 ms late, so the
//! in-sync pairing teaches the table what the operator did about a torso that has moved on since; in this
//! simulator the torso pitch wobbles at the step rate and a 250 ms lag is close to half a wobble, so the
//! in-sync table even learns the wrong slope (docs/experiments/learned-policy-pairing.md).

use std::collections::BTreeMap;
use std::path::Path;
use std::time::Duration;

use control::policy::DemonstrationSample;
use control::smoothing::ImuSmoother;
use protocol::{HipCorrection, Imu, SensorFrame};

/// The fields of a `/station/inputs` record that learning needs; the rest of the record is ignored so the
/// station may add fields without breaking old logs.
#[derive(Debug, serde::Deserialize)]
struct InputFields {
    sensor_sequence: Option<u64>,
    demonstration: Option<HipCorrection>,
}

/// The topic of the robot's sensor frames.
pub const SENSORS_TOPIC: &str = "/robot/sensors";
/// The topic of the station's step inputs (with the demonstration correction).
pub const INPUTS_TOPIC: &str = "/station/inputs";

/// One log's demonstrations as recorded: its sensor frames and the corrections given against them, each
/// by sensor sequence.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct DemonstrationLog {
    /// Every `/robot/sensors` frame.
    pub frames: BTreeMap<u64, SensorFrame>,
    /// Every demonstration correction of `/station/inputs`, by the sequence of the frame it answered.
    pub corrections: BTreeMap<u64, HipCorrection>,
}

/// Read the frames and corrections of one log.
pub fn read_demonstration_log(path: &Path) -> Result<DemonstrationLog, logs::LogsError> {
    let mut index = logs::LogIndex::open(path)?;
    let mut log = DemonstrationLog::default();
    for message in index.topic_between(SENSORS_TOPIC, 0, u64::MAX)? {
        let frame: SensorFrame = message.decode()?;
        log.frames.insert(frame.sequence, frame);
    }
    for message in index.topic_between(INPUTS_TOPIC, 0, u64::MAX)? {
        let input: InputFields = message.decode()?;
        if let (Some(sequence), Some(correction)) = (input.sensor_sequence, input.demonstration) {
            log.corrections.insert(sequence, correction);
        }
    }
    Ok(log)
}

/// The demonstration samples in one log, in frame order, each correction paired with the reading `lag`
/// before its frame.
pub fn demonstrations_in_log(
    path: &Path,
    lag: Duration,
) -> Result<Vec<DemonstrationSample>, logs::LogsError> {
    let log = read_demonstration_log(path)?;
    Ok(pair_and_smooth(&log.frames, &log.corrections, lag))
}

/// A paired sample with the correction of the frame before it, which the hand model needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairedStep {
    /// The sequence number of the corrected frame.
    pub sequence: u64,
    /// The correction and the reading it answered.
    pub sample: DemonstrationSample,
    /// The correction of the previous frame, when that frame was received and corrected.
    pub previous_correction: Option<HipCorrection>,
    /// The smoothed reading one frame before the one paired, when that frame is in the same unbroken run;
    /// the hand fit's instrument (`control::policy::LaggedStep::previous_reading`).
    pub previous_imu: Option<Imu>,
}

/// Smooth every frame's IMU in sequence order (as the agent's executor does) and pair each correction with
/// the newest smoothed reading at least `lag` older than its frame. A correction whose lagged reading lies
/// before the first frame, or before a run of lost frames, is left out: that reading is unknown.
pub fn pair_and_smooth(
    frames: &BTreeMap<u64, SensorFrame>,
    corrections: &BTreeMap<u64, HipCorrection>,
    lag: Duration,
) -> Vec<DemonstrationSample> {
    paired_steps(frames, corrections, lag)
        .into_iter()
        .map(|step| step.sample)
        .collect()
}

/// [`pair_and_smooth`], keeping each step's previous correction.
pub fn paired_steps(
    frames: &BTreeMap<u64, SensorFrame>,
    corrections: &BTreeMap<u64, HipCorrection>,
    lag: Duration,
) -> Vec<PairedStep> {
    let lag_ns = u64::try_from(lag.as_nanos()).unwrap_or(u64::MAX);
    let mut smoother = ImuSmoother::default();
    let mut steps = Vec::new();
    // The smoothed readings since the last gap, (robot time, reading), in time order.
    let mut segment: Vec<(u64, Imu)> = Vec::new();
    let mut previous: Option<u64> = None;
    for (sequence, frame) in frames {
        let after_gap = previous.is_some_and(|last| sequence - last > 1);
        if after_gap {
            // Lost frames break the window; start afresh like an executor that restarted.
            smoother.clear();
            segment.clear();
        }
        previous = Some(*sequence);
        segment.push((frame.robot_time_ns, smoother.push(&frame.imu)));
        let Some(correction) = corrections.get(sequence) else {
            continue;
        };
        let Some(seen) = frame.robot_time_ns.checked_sub(lag_ns) else {
            continue;
        };
        let newer = segment.partition_point(|(time, _)| *time <= seen);
        if let Some(index) = newer.checked_sub(1) {
            let previous_correction = if after_gap {
                None
            } else {
                sequence
                    .checked_sub(1)
                    .and_then(|before| corrections.get(&before))
                    .copied()
            };
            steps.push(PairedStep {
                sequence: *sequence,
                sample: DemonstrationSample {
                    imu: segment[index].1,
                    correction: *correction,
                },
                previous_correction,
                previous_imu: index
                    .checked_sub(1)
                    .and_then(|before| segment.get(before))
                    .map(|(_, imu)| *imu),
            });
        }
    }
    steps
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(count: u64) -> BTreeMap<u64, SensorFrame> {
        (0..count)
            .map(|sequence| {
                let mut frame = SensorFrame {
                    sequence,
                    robot_time_ns: sequence * 12_000_000,
                    ..SensorFrame::default()
                };
                frame.imu.accelerometer.x = sequence as f32;
                (sequence, frame)
            })
            .collect()
    }

    #[test]
    fn pairs_corrections_with_the_smoothed_frame_of_the_same_sequence() {
        let correction = HipCorrection {
            left_roll: 0.02,
            ..HipCorrection::default()
        };
        let corrections = BTreeMap::from([(6_u64, correction), (42, correction)]);
        let samples = pair_and_smooth(&frames(10), &corrections, Duration::ZERO);
        assert_eq!(samples.len(), 1);
        // Mean of 5 over x = 2..=6.
        assert_eq!(samples[0].imu.accelerometer.x, 4.0);
        assert_eq!(samples[0].correction, correction);
    }

    #[test]
    fn a_reaction_lag_pairs_with_the_reading_the_operator_saw() {
        let correction = HipCorrection {
            right_pitch: 0.05,
            ..HipCorrection::default()
        };
        let corrections: BTreeMap<u64, HipCorrection> =
            (0..30).map(|sequence| (sequence, correction)).collect();
        // 250 ms at 12 ms per frame: frame 20 saw frame 0 (240 ms earlier), frame 29 frame 9.
        let samples = pair_and_smooth(&frames(30), &corrections, Duration::from_millis(250));
        assert_eq!(samples.len(), 30 - 21);
        // Frame 21 pairs with frame 0 (252 ms earlier): the smoothed reading there is 0.
        assert_eq!(samples[0].imu.accelerometer.x, 0.0);
        // Frame 29 pairs with frame 8 (mean of 4..=8 = 6).
        assert_eq!(samples[8].imu.accelerometer.x, 6.0);
        // A gap forgets the readings before it.
        let mut gapped = frames(30);
        gapped.remove(&15);
        let samples = pair_and_smooth(&gapped, &corrections, Duration::from_millis(250));
        assert!(samples.is_empty(), "{} samples", samples.len());
    }

    #[test]
    fn reads_demonstrations_back_from_a_recorded_log() {
        use logs::{Recorder, RecorderOptions, SessionInfo, Topic, VirtualClock};

        let directory = std::env::temp_dir().join(format!("policy-log-{}", std::process::id()));
        std::fs::create_dir_all(&directory).unwrap();
        let path = directory.join("demonstration.mcap");
        let session = SessionInfo::new("lockstep", "sim");
        let recorder =
            Recorder::create(&path, &session, RecorderOptions::default(), VirtualClock::new()).unwrap();
        let sensors = Topic::<SensorFrame>::new(SENSORS_TOPIC);
        let inputs = Topic::<session::topics::StepInputRecord>::new(INPUTS_TOPIC);
        for sequence in 0..20_u64 {
            let mut frame = SensorFrame {
                sequence,
                robot_time_ns: sequence * 12_000_000,
                ..SensorFrame::default()
            };
            frame.imu.accelerometer.y = 1.0;
            recorder.try_record(&sensors, &frame);
            let demonstration = (sequence >= 10).then_some(HipCorrection {
                right_pitch: 0.03,
                ..HipCorrection::default()
            });
            let input = session::topics::StepInputRecord {
                time_ns: sequence * 12_000_000,
                sensor_sequence: Some(sequence),
                demonstration,
                events: Vec::new(),
            };
            recorder.try_record(&inputs, &input);
        }
        recorder.finish().unwrap();
        let samples = demonstrations_in_log(&path, Duration::ZERO).unwrap();
        let lagged = demonstrations_in_log(&path, Duration::from_millis(60)).unwrap();
        std::fs::remove_dir_all(&directory).unwrap();
        assert_eq!(samples.len(), 10);
        assert!(samples.iter().all(|sample| sample.correction.right_pitch == 0.03));
        assert!(samples.iter().all(|sample| sample.imu.accelerometer.y == 1.0));
        assert_eq!(lagged.len(), 10);
    }
}
