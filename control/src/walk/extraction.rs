//! Walk-cycle extraction, the playback paper's phase one: logged leg-joint commands are cut into walk
//! periods by their gait phase, each complete period is resampled to a fixed number of timesteps, and the
//! per-timestep mean and variance over all periods form a [`WalkCycle`].
//!
//! It is written for real logs as well as simulated ones: sample times may be irregular (the position in a
//! period comes from the phase, not from counting samples), frames may be missing, and the first and last
//! periods of a log are usually partial. A period is used only if it starts and ends within `maximum_gap`
//! of its boundaries and has no gap wider than that; samples with NaN break a period, so it is dropped.

use std::time::Duration;

use protocol::{LegJoints, WalkCycle, WalkPhase};

use crate::gait::position_of;

/// One logged command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandSample {
    /// When it was commanded (any monotonic clock).
    pub time: Duration,
    /// The walk phase reported with it.
    pub phase: WalkPhase,
    /// The 10 leg-joint commands, rad.
    pub commanded: LegJoints<f32>,
}

/// How to extract.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExtractionSettings {
    /// Timesteps in the extracted cycle (the playback paper's cycle had 52).
    pub timesteps: usize,
    /// Widest allowed hole in a period, and the most that may be missing at either end, as a fraction of
    /// the period.
    pub maximum_gap: f64,
    /// Fewest complete periods for a usable mean.
    pub minimum_cycles: usize,
}

impl Default for ExtractionSettings {
    fn default() -> Self {
        ExtractionSettings {
            timesteps: 52,
            maximum_gap: 0.05,
            minimum_cycles: 3,
        }
    }
}

/// The extracted cycle and how the log was used.
#[derive(Debug, Clone, PartialEq)]
pub struct Extraction {
    /// The mean cycle with its variance.
    pub cycle: WalkCycle,
    /// Complete periods averaged.
    pub cycles_used: usize,
    /// Partial or broken periods left out.
    pub cycles_dropped: usize,
    /// Mean period length of the periods used.
    pub period: Duration,
}

/// Why no cycle could be extracted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExtractionError {
    /// A setting is out of range.
    #[error("extraction setting `{field}` is {value}, expected {expected}")]
    InvalidSetting {
        /// The setting's name.
        field: &'static str,
        /// Its value.
        value: f64,
        /// The allowed range.
        expected: &'static str,
    },
    /// Too few complete periods in the log.
    #[error("log has {complete} complete walk periods ({dropped} partial ones dropped), need {required}")]
    TooFewCycles {
        /// Complete periods found.
        complete: usize,
        /// Partial periods dropped.
        dropped: usize,
        /// The minimum asked for.
        required: usize,
    },
}

struct Segment<'a> {
    samples: &'a [CommandSample],
}

fn is_usable(sample: &CommandSample) -> bool {
    sample.commanded.to_array().iter().all(|value| value.is_finite()) && sample.phase.fraction.is_finite()
}

/// Split into runs of one period each: a run ends when the period number changes, the position wraps
/// backwards, time fails to advance, or a sample is unusable.
fn segments(samples: &[CommandSample]) -> Vec<Segment<'_>> {
    let mut result = Vec::new();
    let mut start = 0;
    for index in 0..=samples.len() {
        let split = match (
            index.checked_sub(1).map(|previous| &samples[previous]),
            samples.get(index),
        ) {
            (Some(previous), Some(current)) => {
                !is_usable(current)
                    || current.phase.cycle != previous.phase.cycle
                    || position_of(&current.phase) < position_of(&previous.phase)
                    || current.time <= previous.time
            }
            _ => true,
        };
        if split {
            if index > start {
                result.push(Segment {
                    samples: &samples[start..index],
                });
            }
            start = if samples.get(index).is_some_and(is_usable) {
                index
            } else {
                index + 1
            };
        }
    }
    result
}

fn is_complete(segment: &Segment<'_>, maximum_gap: f64) -> bool {
    let positions = || segment.samples.iter().map(|sample| position_of(&sample.phase));
    let (Some(first), Some(last)) = (positions().next(), positions().next_back()) else {
        return false;
    };
    let widest = positions()
        .zip(positions().skip(1))
        .fold(0.0f64, |widest, (a, b)| widest.max(b - a));
    segment.samples.len() >= 2 && first <= maximum_gap && last >= 1.0 - maximum_gap && widest <= maximum_gap
}

/// The segment's commands at `timesteps` evenly spaced positions, interpolated linearly (wrapping from
/// the segment's last sample to its first across the period boundary).
fn resample(segment: &Segment<'_>, timesteps: usize, output: &mut Vec<LegJoints<f64>>) {
    output.clear();
    let samples = segment.samples;
    let to_f64 = |joints: LegJoints<f32>| joints.map(f64::from);
    let mut upper = 0;
    for step in 0..timesteps {
        let u = step as f64 / timesteps as f64;
        while upper < samples.len() && position_of(&samples[upper].phase) < u {
            upper += 1;
        }
        let (before, after, before_u, after_u) = match (upper.checked_sub(1), samples.get(upper)) {
            (Some(lower), Some(next)) => (
                lower,
                upper,
                position_of(&samples[lower].phase),
                position_of(&next.phase),
            ),
            (None, _) => (
                samples.len() - 1,
                0,
                position_of(&samples[samples.len() - 1].phase) - 1.0,
                position_of(&samples[0].phase),
            ),
            (Some(lower), None) => (
                lower,
                0,
                position_of(&samples[lower].phase),
                position_of(&samples[0].phase) + 1.0,
            ),
        };
        let span = after_u - before_u;
        let weight = if span > 0.0 {
            ((u - before_u) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (a, b) = (
            to_f64(samples[before].commanded),
            to_f64(samples[after].commanded),
        );
        output.push(a.zip_with(b, |first, second| first + weight * (second - first)));
    }
}

/// Extract the mean walk cycle from a log of commands.
pub fn extract_walk_cycle(
    samples: &[CommandSample],
    settings: &ExtractionSettings,
) -> Result<Extraction, ExtractionError> {
    if !(2..=10_000).contains(&settings.timesteps) {
        return Err(ExtractionError::InvalidSetting {
            field: "timesteps",
            value: settings.timesteps as f64,
            expected: "2..=10000",
        });
    }
    if !(settings.maximum_gap.is_finite() && settings.maximum_gap > 0.0 && settings.maximum_gap < 0.5) {
        return Err(ExtractionError::InvalidSetting {
            field: "maximum_gap",
            value: settings.maximum_gap,
            expected: "between 0 and 0.5 of a period",
        });
    }
    let all = segments(samples);
    let complete: Vec<&Segment<'_>> = all
        .iter()
        .filter(|segment| is_complete(segment, settings.maximum_gap))
        .collect();
    let dropped = all.len() - complete.len();
    let required = settings.minimum_cycles.max(1);
    if complete.len() < required {
        return Err(ExtractionError::TooFewCycles {
            complete: complete.len(),
            dropped,
            required,
        });
    }
    // Welford's running mean and variance per timestep and joint.
    let mut mean = vec![[0.0f64; 10]; settings.timesteps];
    let mut squares = vec![[0.0f64; 10]; settings.timesteps];
    let mut resampled = Vec::with_capacity(settings.timesteps);
    let mut period_total = 0.0;
    for (count, segment) in complete.iter().enumerate() {
        resample(segment, settings.timesteps, &mut resampled);
        let n = (count + 1) as f64;
        for ((mean, squares), joints) in mean.iter_mut().zip(squares.iter_mut()).zip(&resampled) {
            for ((mean, squares), value) in mean.iter_mut().zip(squares.iter_mut()).zip(joints.to_array()) {
                let delta = value - *mean;
                *mean += delta / n;
                *squares += delta * (value - *mean);
            }
        }
        let (first, last) = (&segment.samples[0], &segment.samples[segment.samples.len() - 1]);
        let covered = position_of(&last.phase) - position_of(&first.phase);
        period_total += (last.time - first.time).as_secs_f64() / covered;
    }
    let used = complete.len() as f64;
    let period = period_total / used;
    let phase_count = complete[0].samples[0].phase.phase_count.max(1);
    let to_joints = |values: [f64; 10]| LegJoints::from_array(values.map(|value| value as f32));
    Ok(Extraction {
        cycle: WalkCycle {
            sample_time: period / settings.timesteps as f64,
            mean: mean.into_iter().map(to_joints).collect(),
            variance: squares
                .into_iter()
                .map(|values| to_joints(values.map(|value| value / used)))
                .collect(),
            phase_count,
        },
        cycles_used: complete.len(),
        cycles_dropped: dropped,
        period: Duration::from_secs_f64(period),
    })
}
