//! `lab demonstrate --teacher --rounds K`: repeated rounds of demonstration and learning, the playback
//! paper's Algorithm 1 run as DAgger runs it.
//!
//! Round 0 records the teacher (`crate::teacher`) correcting the open-loop walk. Every later round k runs
//! the policy learned after round k−1 on the robot while the teacher corrects on top; each cycle's label
//! is what the robot did plus the teacher's correction. The samples of all rounds so far are aggregated
//! and a new policy is learned from them ([`learn_stepping`]), which is evaluated on the development
//! trial seeds. Every round's demonstrations use new seeds, so no two rounds see the same pushes.
//!
//! The learner is the multi-input linear model the robot core already runs allocation-free
//! (`CorrectionPolicy::Stepping`): both hip pitches from the torso pitch, the forward placement from the
//! torso pitch and its rate (gyroscope Y), the sideways placement from the torso roll and its rate
//! (gyroscope X), each fitted by least squares to the aggregated labels. It reads only the robot's
//! smoothed IMU, never the truth the teacher saw.

use std::path::{Path, PathBuf};
use std::time::Duration;

use protocol::{CorrectionPolicy, FootTerms, HipTerms, LinearTerm, PolicyInput};
use serde::Serialize;
use session::lockstep::LockstepConfig;
use session::lockstep::walk::{NoCorrection, WalkPlan, run_walk};
use session::setup::{Calibration, GaitTiming, WalkChoice};

use crate::plot::{BoxGroup, ChartLabels, box_plot};
use crate::teacher::{TaughtSample, TeacherConfig, TeacherCorrector};

/// Everything a run of rounds is built from.
#[derive(Debug, Clone)]
pub struct RoundsPlan {
    /// Rounds to run (round 0 included).
    pub rounds: u32,
    /// Demonstration sessions per round.
    pub sessions: u32,
    /// Simulated seconds per demonstration session.
    pub duration: Duration,
    /// Seed of the first demonstration session of round 0; sessions count on across rounds.
    pub seed: u64,
    /// Development trial seeds each round's policy is evaluated on: first, count.
    pub evaluation_seeds: (u64, u32),
    /// Time limit of each evaluation run.
    pub evaluation_limit: Duration,
    /// Pair each label with the smoothed reading this long before it (0: in sync).
    pub pairing_lag: Duration,
    /// The teacher, whose seed is replaced by each session's.
    pub teacher: TeacherConfig,
    /// The pushes and actuation errors.
    pub disturbances: sim::DisturbanceConfig,
    /// Where the policies, the report and the plot go.
    pub out: PathBuf,
}

/// One round's figures, as the report prints and `rounds.json` holds them.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RoundReport {
    /// The round, from 0.
    pub round: u32,
    /// Demonstration sessions this round and how many ended in a fall.
    pub sessions: u32,
    /// Of which ended in a fall.
    pub demonstration_falls: u32,
    /// Simulated seconds demonstrated this round.
    pub demonstrated_s: f64,
    /// Samples aggregated over all rounds so far.
    pub aggregated_samples: usize,
    /// The policy learned after this round.
    pub policy_file: PathBuf,
    /// Its coefficients, in words.
    pub coefficients: String,
    /// Evaluation distances per seed, m.
    pub distances_m: Vec<f64>,
    /// Evaluation falls.
    pub falls: u32,
    /// Median evaluation distance, m.
    pub median_m: f64,
    /// Largest evaluation distance, m.
    pub max_m: f64,
}

/// The least-squares fit of `y ≈ a·x1 + b·x2 + c` (a, b, c); `None` when the inputs are degenerate.
pub fn least_squares(rows: &[([f64; 2], f64)]) -> Option<[f64; 3]> {
    let mut normal = [[0.0f64; 4]; 3];
    for &([x1, x2], y) in rows {
        let x = [x1, x2, 1.0, y];
        for (row, &xi) in normal.iter_mut().zip(&x) {
            for (cell, &xj) in row.iter_mut().zip(&x) {
                *cell += xi * xj;
            }
        }
    }
    // Gauss–Jordan with partial pivoting on the 3×4 augmented matrix.
    for column in 0..3 {
        let pivot =
            (column..3).max_by(|&a, &b| normal[a][column].abs().total_cmp(&normal[b][column].abs()))?;
        if normal[pivot][column].abs() < 1e-12 {
            return None;
        }
        normal.swap(column, pivot);
        let pivot_row = normal[column];
        for (index, row) in normal.iter_mut().enumerate() {
            if index != column {
                let factor = row[column] / pivot_row[column];
                for (cell, &above) in row.iter_mut().zip(&pivot_row).skip(column) {
                    *cell -= factor * above;
                }
            }
        }
    }
    let solution = [
        normal[0][3] / normal[0][0],
        normal[1][3] / normal[1][1],
        normal[2][3] / normal[2][2],
    ];
    solution.iter().all(|value| value.is_finite()).then_some(solution)
}

fn term(input: PolicyInput, gain: f64, offset: f64) -> LinearTerm {
    LinearTerm {
        input,
        gain: gain as f32,
        offset: offset as f32,
    }
}

/// Learn the stepping policy from taught samples, each label paired with the reading `lag` before it.
pub fn learn_stepping(samples: &[TaughtSample], lag: Duration) -> Result<CorrectionPolicy, String> {
    let lag = lag.as_secs_f64();
    let mut pitch_rows = Vec::with_capacity(samples.len());
    let mut forward_rows = Vec::with_capacity(samples.len());
    let mut left_rows = Vec::with_capacity(samples.len());
    let mut reading = 0usize;
    for (index, sample) in samples.iter().enumerate() {
        // Samples are in time order within a session and sessions follow each other, each starting its
        // clock again: a label is paired only with a reading of its own session.
        if index > 0 && sample.time < samples[index - 1].time {
            reading = index;
        }
        while reading + 1 < samples.len() && samples[reading + 1].time <= sample.time - lag {
            reading += 1;
        }
        let imu = &samples[reading.min(samples.len() - 1)].imu;
        if samples[reading].time > sample.time
            || (lag > 0.0 && sample.time - samples[reading].time > lag + 0.05)
        {
            continue;
        }
        let (pitch, roll) = (f64::from(imu.angles.pitch), f64::from(imu.angles.roll));
        let (rate_y, rate_x) = (f64::from(imu.gyroscope.y), f64::from(imu.gyroscope.x));
        if ![pitch, roll, rate_x, rate_y]
            .iter()
            .all(|value| value.is_finite())
        {
            continue;
        }
        pitch_rows.push(([pitch, 0.0], f64::from(sample.hip_pitch)));
        forward_rows.push(([pitch, rate_y], f64::from(sample.feet.forward)));
        left_rows.push(([roll, rate_x], f64::from(sample.feet.left)));
    }
    // The hip fit has one input; a second column of zeros would be singular, so it is fitted alone.
    let hips =
        fit_one(&pitch_rows).ok_or("the hip pitch labels cannot be fitted (no spread in torso pitch)")?;
    // A rate that never moved (a degenerate column) leaves the angle alone to explain the placement.
    let fit = |rows: &[([f64; 2], f64)]| {
        least_squares(rows).or_else(|| fit_one(rows).map(|[gain, offset]| [gain, 0.0, offset]))
    };
    let forward =
        fit(&forward_rows).ok_or("the forward placements cannot be fitted (no spread in torso pitch)")?;
    let left = fit(&left_rows).ok_or("the sideways placements cannot be fitted (no spread in torso roll)")?;
    let hip = term(PolicyInput::TorsoPitch, hips[0], hips[1]);
    let zero = term(PolicyInput::TorsoRoll, 0.0, 0.0);
    let policy = CorrectionPolicy::Stepping {
        terms: HipTerms {
            left_roll: zero,
            left_pitch: hip,
            right_roll: zero,
            right_pitch: hip,
        },
        feet: FootTerms {
            forward: [
                term(PolicyInput::TorsoPitch, forward[0], forward[2]),
                term(PolicyInput::GyroscopeY, forward[1], 0.0),
            ],
            left: [
                term(PolicyInput::TorsoRoll, left[0], left[2]),
                term(PolicyInput::GyroscopeX, left[1], 0.0),
            ],
        },
        interval: 1,
    };
    control::policy::validate(&policy).map_err(|error| error.to_string())?;
    Ok(policy)
}

/// `y ≈ a·x + c`.
fn fit_one(rows: &[([f64; 2], f64)]) -> Option<[f64; 2]> {
    let count = rows.len() as f64;
    if rows.len() < 2 {
        return None;
    }
    let mean_x = rows.iter().map(|row| row.0[0]).sum::<f64>() / count;
    let mean_y = rows.iter().map(|row| row.1).sum::<f64>() / count;
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for &([x, _], y) in rows {
        sxx += (x - mean_x) * (x - mean_x);
        sxy += (x - mean_x) * (y - mean_y);
    }
    if sxx <= 1e-12 {
        return None;
    }
    let gain = sxy / sxx;
    Some([gain, mean_y - gain * mean_x])
}

/// The coefficients of a stepping policy, in words.
pub fn describe(policy: &CorrectionPolicy) -> String {
    let CorrectionPolicy::Stepping { terms, feet, .. } = policy else {
        return "not a stepping policy".into();
    };
    format!(
        "hip pitch {:+.3}·pitch {:+.4}; forward {:+.4} m/rad·pitch {:+.4} m/(rad/s)·rate {:+.4} m; \
         left {:+.4} m/rad·roll {:+.4} m/(rad/s)·rate {:+.4} m",
        terms.left_pitch.gain,
        terms.left_pitch.offset,
        feet.forward[0].gain,
        feet.forward[1].gain,
        feet.forward[0].offset,
        feet.left[0].gain,
        feet.left[1].gain,
        feet.left[0].offset,
    )
}

/// Write a stepping policy in the linear policy file format (`kind: hand_tuned_policy`, with `feet`),
/// which `trial --method hand-tuned:FILE` and `learned:FILE` load.
pub fn write_policy(path: &Path, policy: &CorrectionPolicy) -> Result<(), String> {
    let CorrectionPolicy::Stepping {
        terms,
        feet,
        interval,
    } = policy
    else {
        return Err(format!(
            "{}: only a stepping policy is written here",
            path.display()
        ));
    };
    let file = serde_json::json!({
        "kind": "hand_tuned_policy",
        "version": 1,
        "content": { "terms": terms, "interval": interval, "feet": feet },
    });
    let text = serde_json::to_string_pretty(&file).map_err(|error| format!("{}: {error}", path.display()))?;
    std::fs::write(path, text + "\n").map_err(|error| format!("{}: {error}", path.display()))
}

/// Walk `policy` on the plan's evaluation seeds: distances and falls.
fn evaluate(
    plan: &RoundsPlan,
    calibration: &Calibration,
    policy: &CorrectionPolicy,
) -> Result<(Vec<f64>, u32), Box<dyn std::error::Error + Send + Sync>> {
    let (first, count) = plan.evaluation_seeds;
    let (mut distances, mut falls) = (Vec::new(), 0);
    for seed in first..first + u64::from(count) {
        let mut station =
            calibration.station_config_at(&WalkChoice::ShippedPlayback, GaitTiming::Ordinary)?;
        station.policy = Some(policy.clone());
        let config = LockstepConfig::with_simulator(sim::Course::flat(), seed, station)
            .with_disturbances(plan.disturbances)
            .with_imu_calibrated()?;
        let summary = run_walk(
            config,
            &WalkPlan::for_duration(plan.evaluation_limit),
            None,
            &mut NoCorrection,
        )?;
        distances.push(summary.distance_m.max(0.0));
        falls += u32::from(summary.fell);
    }
    Ok((distances, falls))
}

fn median(values: &[f64]) -> f64 {
    let mut sorted = values.to_vec();
    sorted.sort_by(f64::total_cmp);
    match sorted.len() {
        0 => 0.0,
        n if n % 2 == 1 => sorted[n / 2],
        n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

/// Run the rounds, printing a line per round; writes `round_K.json` policies, `rounds.json` and
/// `rounds.png` to the plan's directory.
pub fn run_rounds(
    plan: &RoundsPlan,
    calibration: &Calibration,
) -> Result<Vec<RoundReport>, Box<dyn std::error::Error + Send + Sync>> {
    std::fs::create_dir_all(&plan.out).map_err(|error| format!("{}: {error}", plan.out.display()))?;
    let mut aggregated: Vec<TaughtSample> = Vec::new();
    let mut policy: Option<CorrectionPolicy> = None;
    let mut reports = Vec::new();
    let mut seed = plan.seed;
    // One tick per demonstration session and per round's evaluation (hidden unless stderr is a terminal).
    let steps = u64::from(plan.rounds.max(1)) * (u64::from(plan.sessions.max(1)) + 1);
    let progress = crate::progress::Progress::new(steps, "demonstrate");
    for round in 0..plan.rounds.max(1) {
        let (mut demonstrated_s, mut demonstration_falls) = (0.0, 0);
        for _ in 0..plan.sessions.max(1) {
            let mut station =
                calibration.station_config_at(&WalkChoice::ShippedPlayback, GaitTiming::Ordinary)?;
            station.policy = policy.clone();
            let config = LockstepConfig::with_simulator(sim::Course::flat(), seed, station)
                .with_disturbances(plan.disturbances)
                .with_imu_calibrated()?;
            let teacher = TeacherConfig { seed, ..plan.teacher };
            let mut corrector = TeacherCorrector::new(teacher, policy.as_ref());
            let summary = run_walk(
                config,
                &WalkPlan::for_duration(plan.duration),
                None,
                &mut corrector,
            )?;
            demonstrated_s += summary.duration_s;
            demonstration_falls += u32::from(summary.fell);
            // The last second before a fall shows the teacher failing, not what to do: left out.
            let end = summary.fall_time_s.map_or(f64::INFINITY, |fall| fall - 1.0);
            aggregated.extend(corrector.samples.into_iter().filter(|sample| sample.time < end));
            progress.tick(format!("round {round}: session seed {seed} demonstrated"));
            seed += 1;
        }
        let learned = learn_stepping(&aggregated, plan.pairing_lag)?;
        let policy_file = plan.out.join(format!("round_{round}.json"));
        write_policy(&policy_file, &learned)?;
        let (distances, falls) = evaluate(plan, calibration, &learned)?;
        progress.tick(format!("round {round}: evaluated"));
        let report = RoundReport {
            round,
            sessions: plan.sessions.max(1),
            demonstration_falls,
            demonstrated_s,
            aggregated_samples: aggregated.len(),
            policy_file,
            coefficients: describe(&learned),
            median_m: median(&distances),
            max_m: distances.iter().copied().fold(0.0, f64::max),
            falls,
            distances_m: distances,
        };
        progress.println(format!(
            "round {}: {:.0} s demonstrated ({} of {} sessions fell), {} samples aggregated; learned {}; \
             on seeds {}–{}: {} falls, median {:.2} m, max {:.2} m",
            report.round,
            report.demonstrated_s,
            report.demonstration_falls,
            report.sessions,
            report.aggregated_samples,
            report.coefficients,
            plan.evaluation_seeds.0,
            plan.evaluation_seeds.0 + u64::from(plan.evaluation_seeds.1) - 1,
            report.falls,
            report.median_m,
            report.max_m,
        ));
        reports.push(report);
        policy = Some(learned);
    }
    let json = plan.out.join("rounds.json");
    let text =
        serde_json::to_string_pretty(&reports).map_err(|error| format!("{}: {error}", json.display()))?;
    std::fs::write(&json, text + "\n").map_err(|error| format!("{}: {error}", json.display()))?;
    let groups: Vec<BoxGroup> = reports
        .iter()
        .map(|report| BoxGroup {
            label: format!("round {} ({} falls)", report.round, report.falls),
            values: report.distances_m.clone(),
        })
        .collect();
    let labels = ChartLabels {
        title: format!(
            "Distance per round, development seeds {}–{}, {:.0} s limit",
            plan.evaluation_seeds.0,
            plan.evaluation_seeds.0 + u64::from(plan.evaluation_seeds.1) - 1,
            plan.evaluation_limit.as_secs_f64()
        ),
        x_axis: "round".into(),
        y_axis: "distance before falling (m)".into(),
    };
    box_plot(&plan.out.join("rounds.png"), &labels, &groups)?;
    Ok(reports)
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::{FootPlacement, Imu, TorsoAngles, Vector3};

    #[test]
    fn least_squares_recovers_a_plane() {
        let rows: Vec<([f64; 2], f64)> = (0..50)
            .map(|i| {
                let (x1, x2) = ((i as f64 * 0.37).sin(), (i as f64 * 0.11).cos());
                ([x1, x2], 0.3 * x1 - 0.05 * x2 + 0.01)
            })
            .collect();
        let [a, b, c] = least_squares(&rows).unwrap();
        assert!((a - 0.3).abs() < 1e-9 && (b + 0.05).abs() < 1e-9 && (c - 0.01).abs() < 1e-9);
        assert!(least_squares(&[([1.0, 1.0], 1.0); 5]).is_none());
    }

    #[test]
    fn the_learner_recovers_a_teachers_linear_law_from_sensor_readings() {
        let samples: Vec<TaughtSample> = (0..400)
            .map(|i| {
                let t = i as f64 * 0.012;
                let (pitch, rate) = ((t * 3.0).sin() as f32 * 0.1, (t * 7.0).cos() as f32);
                let roll = (t * 5.0).sin() as f32 * 0.05;
                TaughtSample {
                    time: t,
                    imu: Imu {
                        angles: TorsoAngles { roll, pitch },
                        gyroscope: Vector3::new(0.0, rate, 0.0),
                        ..Imu::default()
                    },
                    hip_pitch: 0.5 * pitch,
                    feet: FootPlacement {
                        forward: 0.2 * pitch + 0.02 * rate,
                        left: -0.1 * roll,
                    },
                }
            })
            .collect();
        let policy = learn_stepping(&samples, Duration::ZERO).unwrap();
        // Two sessions, the second with its clock started again and another law, paired with a lag: the
        // fit must see the second session too (it once paired only the first).
        let mut two = samples.clone();
        two.extend(samples.iter().map(|sample| TaughtSample {
            hip_pitch: 1.5 * sample.imu.angles.pitch,
            ..*sample
        }));
        let lagged = learn_stepping(&two, Duration::from_millis(24)).unwrap();
        let CorrectionPolicy::Stepping { terms: both, .. } = &lagged else {
            panic!("not stepping")
        };
        assert!(both.left_pitch.gain > 0.7, "{}", describe(&lagged));
        let CorrectionPolicy::Stepping { terms, feet, .. } = &policy else {
            panic!("not stepping")
        };
        assert!(
            (terms.left_pitch.gain - 0.5).abs() < 1e-4,
            "{}",
            describe(&policy)
        );
        assert!((feet.forward[0].gain - 0.2).abs() < 1e-4, "{}", describe(&policy));
        assert!(
            (feet.forward[1].gain - 0.02).abs() < 1e-4,
            "{}",
            describe(&policy)
        );
        assert!((feet.left[0].gain + 0.1).abs() < 1e-4, "{}", describe(&policy));
        // The file round-trips through the linear policy format.
        let path = std::env::temp_dir().join(format!("round-policy-{}.json", std::process::id()));
        write_policy(&path, &policy).unwrap();
        let loaded = calibration::policy::load_policy(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert_eq!(loaded, policy);
    }
}
