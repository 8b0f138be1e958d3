//! `station policy`: learn correction policies from demonstrations, and show them.
//!
//! `learn` reads every MCAP log in a directory, pairs each recorded demonstration correction
//! (`/station/inputs`, `demonstration`) with the sensor frame it was given against (`/robot/sensors`, by
//! sequence), smooths the IMU exactly as the agent does before a policy sees it (running mean of 5, in
//! frame order), and fits the per-bin table with `control::policy::learn`. `show` prints a learned or
//! hand-tuned policy; a learned one also gets its Fig. 7 statistics (count, mean, variance per bin) printed
//! and drawn to a PNG: the mean demonstrated correction per populated bin with a bar of ± one standard
//! deviation, one colour per hip joint.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use calibration::file;
use calibration::policy::{HandTunedPolicy, LearnedPolicyFile, load_policy};
use clap::{Args, Subcommand, ValueEnum};
use control::policy::{
    ANGLE_RANGE, JointFit, LearningConfig, SampleSelection, angle_pairing, learn, paper_pairing, tilt_pairing,
};
use protocol::{CorrectionPolicy, HipTerms, PolicyInput};

use crate::CommandResult;

mod operator;
mod pairing;
use crate::plot::{ChartLabels, ErrorPoint, ErrorSeries, PlotError, scatter_with_bars};
pub use operator::{LONGEST_REACTION_LAG, OperatorError, OperatorEstimate, aims, estimate_operator};
pub use pairing::{
    DemonstrationLog, INPUTS_TOPIC, PairedStep, SENSORS_TOPIC, demonstrations_in_log, pair_and_smooth,
    paired_steps, read_demonstration_log,
};

/// Arguments of `station policy`.
#[derive(Debug, Args)]
pub struct PolicyArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: PolicyAction,
}

/// Which sensor each joint's table is indexed by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Pairing {
    /// The paper's Fig. 7: accelerometer X → hip rolls, Y → hip pitches.
    Paper,
    /// Physically matched: accelerometer Y (sideways) → hip rolls, X (forward) → hip pitches.
    Tilt,
    /// The fused torso angles: roll → hip rolls, pitch → hip pitches, binned over ±0.5 rad.
    Angles,
}

/// `station policy` actions.
#[derive(Debug, Subcommand)]
pub enum PolicyAction {
    /// Learn a per-bin policy from demonstration logs.
    Learn {
        /// Directory of demonstration logs.
        #[arg(long)]
        logs: std::path::PathBuf,
        /// Output policy file.
        #[arg(long)]
        out: std::path::PathBuf,
        /// Sensor-to-joint pairing.
        #[arg(long, value_enum, default_value_t = Pairing::Paper)]
        pairing: Pairing,
        /// Correction interval m of the learned policy (Algorithm 1).
        #[arg(long, default_value_t = 1)]
        interval: u32,
        /// Fit only steps where some joint was corrected, as the paper counted its data points.
        #[arg(long)]
        corrected_only: bool,
        /// Pair each correction with the reading this many milliseconds before it, the operator's reaction
        /// time (0: in sync, as the paper recorded).
        #[arg(long, default_value_t = 0, conflicts_with = "operator_model")]
        reaction_lag_ms: u64,
        /// Estimate the operator from the logs (reaction delay, and per joint the hand's first-order lag)
        /// and learn what they aimed at rather than what their hand had reached: see
        /// docs/demonstration.md ("The operator model") and docs/experiments/operator-model-estimator.md.
        /// The shipped learned policy is learned with it.
        #[arg(long)]
        operator_model: bool,
    },
    /// Print a policy, and plot a learned one with `--plot`.
    Show {
        /// Policy file.
        policy: std::path::PathBuf,
        /// Draw the Fig. 7 PNG of a learned policy to this file; nothing is drawn without it.
        #[arg(long, value_name = "PNG")]
        plot: Option<std::path::PathBuf>,
        /// Overwrite the `--plot` file if it exists (refused otherwise).
        #[arg(long)]
        force: bool,
    },
}

/// Run `station policy`.
pub fn run(args: PolicyArgs) -> CommandResult {
    match args.action {
        PolicyAction::Learn {
            logs,
            out,
            pairing,
            interval,
            corrected_only,
            reaction_lag_ms,
            operator_model,
        } => {
            let defaults = LearningConfig::default();
            let (minimum, maximum) = match pairing {
                Pairing::Angles => (-ANGLE_RANGE, ANGLE_RANGE),
                Pairing::Paper | Pairing::Tilt => (defaults.minimum, defaults.maximum),
            };
            let config = LearningConfig {
                pairing: match pairing {
                    Pairing::Paper => paper_pairing(),
                    Pairing::Tilt => tilt_pairing(),
                    Pairing::Angles => angle_pairing(),
                },
                minimum,
                maximum,
                interval,
                selection: if corrected_only {
                    SampleSelection::CorrectedOnly
                } else {
                    SampleSelection::All
                },
                reaction_lag: Duration::from_millis(reaction_lag_ms),
                ..defaults
            };
            learn_command(&logs, &out, config, operator_model)
        }
        PolicyAction::Show { policy, plot, force } => {
            if let Some(path) = &plot {
                crate::output::check_new_output(path, "--plot", force)?;
            }
            show_command(&policy, plot.as_deref())
        }
    }
}

fn mcap_files(directory: &Path) -> Result<Vec<PathBuf>, String> {
    let entries =
        std::fs::read_dir(directory).map_err(|error| format!("{}: {error}", directory.display()))?;
    let mut files: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|entry| entry.path())
        .filter(|path| path.extension().is_some_and(|extension| extension == "mcap"))
        .collect();
    files.sort();
    Ok(files)
}

fn learn_command(
    directory: &Path,
    out: &Path,
    mut config: LearningConfig,
    operator_model: bool,
) -> CommandResult {
    let files = mcap_files(directory)?;
    if files.is_empty() {
        return Err(format!("{}: no .mcap logs in this directory", directory.display()).into());
    }
    let mut logs = Vec::new();
    let mut log_paths = Vec::new();
    let mut used_files = Vec::new();
    for path in &files {
        match read_demonstration_log(path) {
            Ok(log) if log.corrections.is_empty() => {
                eprintln!("{}: no demonstration samples, skipped", path.display())
            }
            Ok(log) => {
                // The file name only: a shipped policy must not carry the paths of the machine it was
                // trained on (calibration/tests/portable.rs checks).
                used_files.push(path.file_name().map_or_else(
                    || path.display().to_string(),
                    |name| name.to_string_lossy().into_owned(),
                ));
                log_paths.push(path);
                logs.push(log);
            }
            // One unreadable log must not throw away a whole session's demonstrations.
            Err(error) => eprintln!("{}: skipped: {error}", path.display()),
        }
    }
    if logs.is_empty() {
        return Err(format!(
            "{}: no readable log with demonstrations among its {} .mcap files",
            directory.display(),
            files.len()
        )
        .into());
    }
    if operator_model {
        let estimate = estimate_operator(&logs, &config.pairing)?;
        print_operator(&estimate);
        config.reaction_lag = estimate.reaction_lag;
        config.hand = Some(estimate.hand);
    }
    let mut samples = Vec::new();
    for (path, log) in log_paths.iter().zip(&logs) {
        let steps = paired_steps(&log.frames, &log.corrections, config.reaction_lag);
        let found = match &config.hand {
            Some(hand) => aims(&steps, hand),
            None => steps.into_iter().map(|step| step.sample).collect(),
        };
        println!("{}: {} demonstration samples", path.display(), found.len());
        samples.extend(found);
    }
    let learned = learn(&samples, &config)?;
    println!(
        "learned from {} samples ({} skipped, {} values rejected, {} corrections clamped)",
        learned.samples_used, learned.samples_skipped, learned.values_rejected, learned.corrections_clamped
    );
    print_fits(&learned.fits);
    let policy_file = LearnedPolicyFile {
        source: format!(
            "{} demonstration logs: {}",
            used_files.len(),
            used_files.join(", ")
        ),
        config,
        learned,
    };
    file::save(out, &policy_file)?;
    println!("wrote {}", out.display());
    Ok(ExitCode::SUCCESS)
}

fn print_operator(estimate: &OperatorEstimate) {
    println!(
        "operator model: reaction delay {} ms (tried 0..={} ms)",
        estimate.reaction_lag.as_millis(),
        LONGEST_REACTION_LAG.as_millis()
    );
    for (name, hand) in named(&estimate.hand.hands) {
        match hand.time_constant(estimate.hand.step) {
            Some(tau) => println!(
                "  {name}: hand lag {:.0} ms (keeps {:.3} a cycle), {} steps, residual {:.2e} rad²",
                tau.as_secs_f64() * 1e3,
                hand.retention,
                hand.steps,
                hand.residual
            ),
            None => {
                println!("  {name}: no hand fitted (never moved, or too few steps): learned as demonstrated")
            }
        }
    }
}

fn named<T>(terms: &HipTerms<T>) -> [(&'static str, &T); 4] {
    [
        ("left_roll", &terms.left_roll),
        ("left_pitch", &terms.left_pitch),
        ("right_roll", &terms.right_roll),
        ("right_pitch", &terms.right_pitch),
    ]
}

/// A sensor pairing in words: `left_roll from accelerometer x, left_pitch from accelerometer y, …`.
fn pairing_words(pairing: &HipTerms<PolicyInput>) -> String {
    named(pairing)
        .iter()
        .map(|(joint, input)| format!("{joint} from {input}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn print_fits(fits: &HipTerms<JointFit>) {
    for (joint, fit) in named(fits) {
        let samples: u32 = fit.bins.iter().map(|bin| bin.count).sum();
        println!(
            "  {joint:<11} from {}: {samples} samples in {} of {} bins, largest step between bins {:.5} rad",
            fit.input,
            fit.populated_bins,
            fit.bins.len(),
            fit.largest_step
        );
    }
}

/// The counterpart of the paper's Fig. 7: for every joint, each bin with data as its mean correction at the
/// bin's centre, with a bar of ± one standard deviation.
pub fn plot_fits(path: &Path, fits: &HipTerms<JointFit>) -> Result<(), PlotError> {
    let series: Vec<ErrorSeries> = named(fits)
        .into_iter()
        .map(|(joint, fit)| {
            let width = f64::from(fit.maximum - fit.minimum) / fit.bins.len().max(1) as f64;
            let points = fit
                .bins
                .iter()
                .enumerate()
                .filter(|(_, bin)| bin.count > 0)
                .map(|(index, bin)| {
                    let mean = f64::from(bin.mean);
                    let deviation = f64::from(bin.variance).max(0.0).sqrt();
                    ErrorPoint {
                        x: f64::from(fit.minimum) + (index as f64 + 0.5) * width,
                        y: mean,
                        low: mean - deviation,
                        high: mean + deviation,
                        samples: Some(u64::from(bin.count)),
                    }
                })
                .collect();
            ErrorSeries {
                label: format!("{joint} from {}", fit.input),
                points,
            }
        })
        .collect();
    let labels = ChartLabels {
        title: "Demonstrated correction per sensor bin: mean ± standard deviation".to_owned(),
        x_axis: axis_label(fits).to_owned(),
        y_axis: "hip correction (rad)".to_owned(),
    };
    scatter_with_bars(path, &labels, &series)
}

/// The x axis names the unit of the sensors the tables are indexed by.
fn axis_label(fits: &HipTerms<JointFit>) -> &'static str {
    let angles = named(fits)
        .iter()
        .all(|(_, fit)| matches!(fit.input, PolicyInput::TorsoRoll | PolicyInput::TorsoPitch));
    if angles {
        "smoothed torso angle (rad)"
    } else {
        "smoothed accelerometer reading (m/s²)"
    }
}

fn show_command(path: &Path, plot: Option<&Path>) -> CommandResult {
    let bytes = std::fs::read(path).map_err(|error| format!("{}: {error}", path.display()))?;
    if let Ok(learned) = file::parse::<LearnedPolicyFile>(path, &bytes) {
        println!("learned policy from {}", learned.source);
        println!(
            "{} samples, {} corrections clamped; pairing {}",
            learned.learned.samples_used,
            learned.learned.corrections_clamped,
            pairing_words(&learned.config.pairing)
        );
        print_fits(&learned.learned.fits);
        print_binned(&learned.learned.policy, &learned.learned.fits);
        if let Some(plot) = plot {
            plot_fits(plot, &learned.learned.fits)?;
            println!("wrote {} (mean ± standard deviation per bin)", plot.display());
        }
        return Ok(ExitCode::SUCCESS);
    }
    if let Ok(hand_tuned) = file::parse::<HandTunedPolicy>(path, &bytes) {
        println!(
            "hand-tuned linear policy, every {} cycle(s): C = A·X + B",
            hand_tuned.interval
        );
        for (joint, term) in named(&hand_tuned.terms) {
            println!(
                "  {joint:<11} = {:+.4} · {} {:+.4}",
                term.gain, term.input, term.offset
            );
        }
        println!("(no PNG: a linear policy has no per-bin statistics to draw)");
        return Ok(ExitCode::SUCCESS);
    }
    // Neither kind parsed: report the reason the generic loader gives, which names the field.
    let error = load_policy(path)
        .err()
        .map_or_else(|| "unknown policy file".to_owned(), |e| e.to_string());
    Err(error.into())
}

/// Print every 8th bin of each table with its Fig. 7 statistics.
fn print_binned(policy: &CorrectionPolicy, fits: &HipTerms<JointFit>) {
    let CorrectionPolicy::Binned { terms, interval } = policy else {
        return;
    };
    println!("binned policy, every {interval} cycle(s); every 8th bin shown");
    for ((joint, term), (_, fit)) in named(terms).into_iter().zip(named(fits)) {
        println!("  {joint} from {}", term.input);
        println!(
            "    {:>9} {:>6} {:>9} {:>10} {:>9}",
            "sensor", "count", "mean", "variance", "table"
        );
        let bins = term.correction.len();
        let width = (term.maximum - term.minimum) / bins as f32;
        for index in (0..bins).step_by(8) {
            let centre = term.minimum + (index as f32 + 0.5) * width;
            let bin = fit.bins.get(index).copied().unwrap_or_default();
            println!(
                "    {centre:>9.3} {:>6} {:>+9.5} {:>10.2e} {:>+9.5}",
                bin.count, bin.mean, bin.variance, term.correction[index]
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use control::policy::DemonstrationSample;
    use protocol::HipCorrection;

    #[test]
    fn the_fig7_png_is_drawn_from_a_learned_fit() {
        // Demonstrations that answer a sideways reading with the opposite correction, with some scatter.
        let samples: Vec<DemonstrationSample> = (0..400)
            .map(|index| {
                let reading = (index % 40) as f32 * 0.1 - 2.0;
                let scatter = if index % 2 == 0 { 0.002 } else { -0.002 };
                let mut imu = protocol::Imu::default();
                imu.accelerometer.x = reading;
                imu.accelerometer.y = -reading;
                let value = -0.01 * reading + scatter;
                DemonstrationSample {
                    imu,
                    correction: HipCorrection {
                        left_roll: value,
                        left_pitch: value,
                        right_roll: value,
                        right_pitch: value,
                    },
                }
            })
            .collect();
        let learned = learn(&samples, &LearningConfig::default()).unwrap();
        let path = std::env::temp_dir().join(format!("policy-fig7-{}.png", std::process::id()));
        plot_fits(&path, &learned.fits).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"));
    }

    #[test]
    fn every_shipped_policy_file_loads_and_shows() {
        let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("../calibration/data");
        let mut shipped = 0;
        for entry in std::fs::read_dir(&data).unwrap() {
            let path = entry.unwrap().path();
            let is_policy = path
                .file_name()
                .is_some_and(|name| name.to_string_lossy().starts_with("policy_"));
            if !is_policy || path.extension().is_none_or(|extension| extension != "json") {
                continue;
            }
            load_policy(&path).unwrap();
            let plot = std::env::temp_dir().join(format!("shipped-{}-{shipped}.png", std::process::id()));
            assert_eq!(show_command(&path, Some(&plot)).unwrap(), ExitCode::SUCCESS);
            let _ = std::fs::remove_file(&plot);
            shipped += 1;
        }
        assert!(
            shipped >= 2,
            "expected the hand-tuned and the learned policy, found {shipped}"
        );
    }
}
