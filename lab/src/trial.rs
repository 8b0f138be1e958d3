//! `station trial`: repeated lockstep walks with the default disturbances (or those the flags give) until
//! a fall or the time limit, per correction method — the counterpart of the playback paper's Fig. 8.
//!
//! Every run plays back the shipped walk cycle (the paper's open-loop walk) on flat ground; the methods
//! differ only in the correction policy uploaded to the agent, which runs it itself. `--compare` runs
//! several methods on the same seeds, and `--plot` draws the distances as one box per method.

mod falls;
mod paired;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::Args;
use protocol::CorrectionPolicy;
use serde::{Deserialize, Serialize};

use crate::CommandResult;
use crate::plot::{BoxGroup, ChartLabels, PlotError, box_plot};
use crate::progress::Progress;
use crate::shard::{self, ShardArgs};
pub use falls::{
    FALL_CAUSE_WINDOW, FallCauses, TrialRun, first_double_push, pushes_before, time_after_pushes,
};
pub use paired::{INTERVAL_CONFIDENCE, PairedComparison, TIE_TOLERANCE_M, compare};
use session::disturbances::{DisturbanceArgs, DisturbanceRecord};
use session::lockstep::walk::{NoCorrection, WalkPlan, run_walk};
use session::lockstep::{LockstepConfig, LockstepRecorder};
use session::setup::{
    Calibration, CalibrationArgs, GaitTiming, WalkChoice, resolve_hand_tuned_policy, resolve_learned_policy,
};

/// Arguments of `station trial`.
#[derive(Debug, Args)]
pub struct TrialArgs {
    /// `open-loop`, `hand-tuned[:POLICY]` or `learned[:POLICY]`; without a file, the user's override or the
    /// embedded shipped policy (docs/calibration.md).
    #[arg(long, required_unless_present = "compare", conflicts_with = "compare")]
    pub method: Option<String>,
    /// Several methods, comma-separated, each run with the same seeds (e.g.
    /// `open-loop,hand-tuned,learned` or `open-loop,learned:my_policy.json`).
    #[arg(long, value_delimiter = ',')]
    pub compare: Vec<String>,
    /// Number of runs.
    #[arg(long, default_value_t = 20)]
    pub runs: u32,
    /// Seed of the first run; run k uses seed + k.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Simulated time limit per run, seconds.
    #[arg(long, default_value_t = 120.0)]
    pub limit: f64,
    /// The walk cycle to play back (default: the user's `walk_cycle.json` override, else the embedded
    /// shipped one).
    #[arg(long, value_name = "FILE")]
    pub walk_cycle: Option<PathBuf>,
    /// Print one JSON object per method, one per line.
    #[arg(long)]
    pub json: bool,
    /// Write a box plot of the distances (one box per method) to this PNG; nothing is drawn without it.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Overwrite the `--plot` file if it exists (refused otherwise, before any run).
    #[arg(long)]
    pub force: bool,
    /// Record every run to an MCAP log in this directory (`trial_<method>_seed<N>.mcap`), for review and
    /// replay; nothing is recorded without it.
    #[arg(long)]
    pub record_dir: Option<PathBuf>,
    /// The pushes and actuation errors; the defaults are the frozen benchmark's profile.
    #[command(flatten)]
    pub disturbances: DisturbanceArgs,
    /// The gait database and terrain model; default: the user's overrides, else the embedded ones.
    #[command(flatten)]
    pub calibration: CalibrationArgs,
    /// Run one shard of the runs and keep each run's result for `merge` (docs/lab.md).
    #[command(flatten)]
    pub shard: ShardArgs,
}

impl TrialArgs {
    /// The methods to run, in order: `--method`, or every `--compare` entry.
    pub fn methods(&self) -> Vec<String> {
        match &self.method {
            Some(method) => vec![method.clone()],
            None => self
                .compare
                .iter()
                .map(|method| method.trim().to_owned())
                .filter(|method| !method.is_empty())
                .collect(),
        }
    }
}

/// What `--json` prints. Field names are relied on by scripts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrialReport {
    /// The method as given.
    pub method: String,
    /// Distance before falling (or at the time limit) per run, metres.
    pub runs: Vec<f64>,
    /// Runs that ended in a fall.
    pub falls: u32,
    /// Smallest distance.
    pub min_m: f64,
    /// Median distance.
    pub median_m: f64,
    /// Largest distance.
    pub max_m: f64,
    /// The seeds, first and last.
    pub seeds: [u64; 2],
    /// Each run with its fall time and the pushes just before the fall.
    pub details: Vec<TrialRun>,
    /// The falls counted by the pushes before them.
    pub fall_causes: FallCauses,
    /// The pushes and actuation errors every run faced.
    pub disturbances: DisturbanceRecord,
    /// With `--compare`: this method against each method listed before it, seed by seed.
    pub paired: Vec<PairedComparison>,
}

/// The policy a method names: `hand-tuned` and `learned` alone are the user's override or the embedded
/// shipped policy, `hand-tuned:FILE` and `learned:FILE` a file of one's own.
pub fn method_policy(
    method: &str,
) -> Result<Option<CorrectionPolicy>, Box<dyn std::error::Error + Send + Sync>> {
    match method.split_once(':') {
        None if method == "open-loop" => Ok(None),
        None if method == "hand-tuned" => Ok(Some(resolve_hand_tuned_policy(None)?.value)),
        None if method == "learned" => Ok(Some(resolve_learned_policy(None)?.value)),
        Some(("hand-tuned", file)) if !file.is_empty() => {
            Ok(Some(resolve_hand_tuned_policy(Some(Path::new(file)))?.value))
        }
        Some(("learned", file)) if !file.is_empty() => {
            Ok(Some(resolve_learned_policy(Some(Path::new(file)))?.value))
        }
        _ => Err(
            format!("--method {method:?}: expected open-loop, hand-tuned[:POLICY] or learned[:POLICY]")
                .into(),
        ),
    }
}

/// The median of `values` (which must not be empty).
fn median(sorted: &[f64]) -> f64 {
    let middle = sorted.len() / 2;
    if sorted.len().is_multiple_of(2) {
        (sorted[middle - 1] + sorted[middle]) / 2.0
    } else {
        sorted[middle]
    }
}

/// Everything that decides a trial sweep's results: every shard of one sweep must have the same, and
/// `merge` refuses to mix sweeps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialSweep {
    /// The methods, in order.
    pub methods: Vec<String>,
    /// Runs per method.
    pub runs: u32,
    /// Seed of the first run.
    pub seed: u64,
    /// Simulated time limit per run, s.
    pub limit_s: f64,
    /// The walk cycle file, when not the user's or the embedded one.
    pub walk_cycle: Option<PathBuf>,
    /// The gait database file, when not the user's or the embedded one.
    pub gait_database: Option<PathBuf>,
    /// The terrain model file, when not the user's or the embedded one.
    pub tdsm_model: Option<PathBuf>,
    /// The pushes and actuation errors.
    pub disturbances: sim::DisturbanceConfig,
}

impl TrialSweep {
    /// The sweep `args` describe, checked.
    pub fn of(args: &TrialArgs) -> Result<TrialSweep, Box<dyn std::error::Error + Send + Sync>> {
        if args.runs == 0 {
            return Err("--runs must be at least 1".into());
        }
        if !(args.limit.is_finite() && args.limit > 0.0) {
            return Err(format!("--limit {} must be a positive number of seconds", args.limit).into());
        }
        Ok(TrialSweep {
            methods: args.methods(),
            runs: args.runs,
            seed: args.seed,
            limit_s: args.limit,
            walk_cycle: args.walk_cycle.clone(),
            gait_database: args.calibration.gait_database.clone(),
            tdsm_model: args.calibration.tdsm_model.clone(),
            disturbances: args.disturbances.config()?,
        })
    }

    /// Items in the sweep: every run of every method.
    pub fn items(&self) -> u64 {
        self.methods.len() as u64 * u64::from(self.runs)
    }

    fn calibration(&self) -> CalibrationArgs {
        CalibrationArgs {
            gait_database: self.gait_database.clone(),
            tdsm_model: self.tdsm_model.clone(),
        }
    }
}

/// One run's result, as the report needs it (and as `--results` keeps it).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialItem {
    /// The method, as given.
    pub method: String,
    /// The run, from 0 (its seed is the sweep's seed plus this).
    pub run: u32,
    /// Whether it fell.
    pub fell: bool,
    /// Simulated time walked, s.
    pub duration_s: f64,
    /// Time within [`FALL_CAUSE_WINDOW`] after a push, s.
    pub after_pushes_s: f64,
    /// The run as the report lists it.
    pub detail: TrialRun,
}

/// Runs `runs` of `method` in `sweep` (the others are another shard's), recorded to `record_dir` if given.
fn run_items(
    sweep: &TrialSweep,
    method: &str,
    runs: impl Iterator<Item = u32>,
    record_dir: Option<&Path>,
) -> Result<Vec<TrialItem>, Box<dyn std::error::Error + Send + Sync>> {
    let policy = method_policy(method)?;
    let calibration = Calibration::load(&sweep.calibration())?;
    let walk = match &sweep.walk_cycle {
        Some(path) => WalkChoice::Playback(path.clone()),
        None => WalkChoice::ShippedPlayback,
    };
    let runs: Vec<u32> = runs.collect();
    let progress = Progress::new(runs.len() as u64, &format!("trial {method}"));
    let mut items = Vec::new();
    for run in runs {
        let seed = sweep.seed + u64::from(run);
        let mut station = calibration.station_config_at(&walk, GaitTiming::Ordinary)?;
        station.policy = policy.clone();
        let config = LockstepConfig::with_simulator(sim::Course::flat(), seed, station)
            .with_disturbances(sweep.disturbances)
            .with_imu_calibrated()?;
        let plan = WalkPlan::for_duration(Duration::from_secs_f64(sweep.limit_s));
        let recorder = match record_dir {
            Some(directory) => Some(trial_recorder(directory, method, seed, &config)?),
            None => None,
        };
        let summary = run_walk(config, &plan, recorder, &mut NoCorrection)?;
        progress.tick(if summary.fell {
            format!("seed {seed} fell after {:.0} s", summary.duration_s)
        } else {
            format!("seed {seed} walked {:.1} m", summary.distance_m)
        });
        items.push(TrialItem {
            method: method.to_owned(),
            run,
            fell: summary.fell,
            duration_s: summary.duration_s,
            after_pushes_s: time_after_pushes(&summary.pushes, summary.duration_s, FALL_CAUSE_WINDOW),
            detail: TrialRun::of(&summary),
        });
    }
    progress.finish();
    Ok(items)
}

/// The report of `method` from its runs in `sweep`, in run order. The same function serves one process
/// and a merge of shards, which is what makes their reports identical.
pub fn report_of(method: &str, sweep: &TrialSweep, items: &[TrialItem]) -> TrialReport {
    let distances: Vec<f64> = items.iter().map(|item| item.detail.distance_m.max(0.0)).collect();
    let falls = items.iter().map(|item| u32::from(item.fell)).sum();
    let details: Vec<TrialRun> = items.iter().map(|item| item.detail.clone()).collect();
    let (mut walked_s, mut after_pushes_s) = (0.0, 0.0);
    for item in items {
        walked_s += item.duration_s;
        after_pushes_s += item.after_pushes_s;
    }
    let fall_causes = FallCauses::of(&details, walked_s, after_pushes_s);
    let mut sorted = distances.clone();
    sorted.sort_by(f64::total_cmp);
    TrialReport {
        method: method.to_owned(),
        min_m: sorted.first().copied().unwrap_or(0.0),
        median_m: if sorted.is_empty() { 0.0 } else { median(&sorted) },
        max_m: sorted.last().copied().unwrap_or(0.0),
        runs: distances,
        falls,
        seeds: [sweep.seed, sweep.seed + u64::from(sweep.runs.max(1)) - 1],
        details,
        fall_causes,
        disturbances: DisturbanceRecord::of(&sweep.disturbances),
        paired: Vec::new(),
    }
}

/// Run the trials of one method with the seeds, limit and walk cycle of `args` (all runs, whatever the
/// shard).
pub fn trials(
    method: &str,
    args: &TrialArgs,
) -> Result<TrialReport, Box<dyn std::error::Error + Send + Sync>> {
    let sweep = TrialSweep::of(args)?;
    let items = run_items(&sweep, method, 0..sweep.runs, args.record_dir.as_deref())?;
    Ok(report_of(method, &sweep, &items))
}

/// The recorder of one trial run, in `directory` (created if missing), named by method and seed.
fn trial_recorder(
    directory: &Path,
    method: &str,
    seed: u64,
    config: &LockstepConfig,
) -> Result<LockstepRecorder, Box<dyn std::error::Error + Send + Sync>> {
    std::fs::create_dir_all(directory).map_err(|error| format!("{}: {error}", directory.display()))?;
    let mut session = logs::SessionInfo::new("lockstep-trial", "sim").with_seed(seed);
    session.extra.insert("method".into(), method.to_owned());
    DisturbanceRecord::note_in(&config.sim.disturbances, &mut session);
    let name = short_name(method).replace(':', "-");
    let path = directory.join(format!("trial_{name}_seed{seed:04}.mcap"));
    Ok(LockstepRecorder::create(&path, &session, &config.station)?)
}

/// Draw the distances of every report as one box (the counterpart of the paper's Fig. 8).
pub fn plot_reports(path: &Path, reports: &[TrialReport]) -> Result<(), PlotError> {
    let groups: Vec<BoxGroup> = reports
        .iter()
        .map(|report| BoxGroup {
            label: format!("{}, {} falls", axis_name(&report.method), report.falls),
            values: report.runs.clone(),
        })
        .collect();
    let seeds = reports.first().map_or([0, 0], |report| report.seeds);
    let runs = reports.first().map_or(0, |report| report.runs.len());
    // "Before falling" only when something fell: otherwise every run reached the time limit.
    let fell = reports.iter().any(|report| report.falls > 0);
    let (title, y_axis) = if fell {
        (
            format!(
                "Distance before falling, {runs} runs per method, seeds {}-{}",
                seeds[0], seeds[1]
            ),
            "distance walked before falling or the time limit (m)",
        )
    } else {
        (
            format!(
                "Distance walked, {runs} runs per method, seeds {}-{}: no run fell",
                seeds[0], seeds[1]
            ),
            "distance walked in the time limit (m)",
        )
    };
    let labels = ChartLabels {
        title,
        x_axis: "correction method".to_owned(),
        y_axis: y_axis.to_owned(),
    };
    box_plot(path, &labels, &groups)
}

/// `learned:calibration/data/policy_learned.json` is too long for an axis label; the file stem names it.
fn short_name(method: &str) -> String {
    match method.split_once(':') {
        Some((kind, file)) => {
            let stem = Path::new(file)
                .file_stem()
                .map_or_else(|| file.to_owned(), |stem| stem.to_string_lossy().into_owned());
            format!("{kind}:{stem}")
        }
        None => method.to_owned(),
    }
}

/// A box's name under the axis, where four must fit side by side: `hand-tuned:…/policy_hand_tuned_feet.json`
/// is `hand-tuned-feet`, since the file stem already says the kind; other files keep `kind:stem`.
fn axis_name(method: &str) -> String {
    let short = short_name(method);
    let Some((kind, stem)) = short.split_once(':') else {
        return short;
    };
    let stem = stem.strip_prefix("policy_").unwrap_or(stem).replace('_', "-");
    if stem.starts_with(kind) { stem } else { short }
}

/// One line of text for a paired comparison.
fn describe_comparison(comparison: &PairedComparison) -> String {
    let interval = match (
        comparison.median_difference_interval_m,
        comparison.interval_confidence,
    ) {
        (Some([low, high]), Some(confidence)) => {
            format!(
                " ({:.1} % interval {low:+.2} to {high:+.2} m)",
                100.0 * confidence
            )
        }
        _ => " (too few seeds for an interval)".to_owned(),
    };
    format!(
        "against {} on the same seeds: farther on {}, less far on {}, within {} m on {}; median \
         difference {:+.2} m{interval}; sign test p = {}",
        short_name(&comparison.against),
        comparison.farther,
        comparison.shorter,
        TIE_TOLERANCE_M,
        comparison.ties,
        comparison.median_difference_m,
        probability(comparison.sign_test_p)
    )
}

/// A p-value to three decimals, or in scientific notation below 0.001 so that it never reads as 0.
fn probability(p: f64) -> String {
    if p < 0.001 {
        format!("{p:.1e}")
    } else {
        format!("{p:.3}")
    }
}

/// Run `station trial`.
pub fn run(args: TrialArgs) -> CommandResult {
    args.shard.check()?;
    if let Some(path) = &args.plot {
        crate::output::check_new_output(path, "--plot", args.force)?;
    }
    let sweep = TrialSweep::of(&args)?;
    if sweep.methods.is_empty() {
        return Err("--compare names no method".into());
    }
    // Check every method before the first (long) run, so a typo in the last one fails at once.
    for method in &sweep.methods {
        method_policy(method)?;
    }
    let shard = args.shard.shard;
    let keep = |index: usize, items: &[TrialItem]| -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
        if let Some(directory) = &args.shard.results {
            for item in items {
                let number = index as u64 * u64::from(sweep.runs) + u64::from(item.run);
                shard::write_result(directory, "trial", &sweep, sweep.items(), number, item)?;
            }
        }
        Ok(())
    };
    if !shard.is_whole() {
        let mut written = 0;
        for (index, method) in sweep.methods.iter().enumerate() {
            let first = index as u64 * u64::from(sweep.runs);
            let runs = (0..sweep.runs).filter(|run| shard.takes(first + u64::from(*run)));
            let items = run_items(&sweep, method, runs, args.record_dir.as_deref())?;
            keep(index, &items)?;
            written += items.len();
        }
        let directory = args
            .shard
            .results
            .as_deref()
            .map_or_else(String::new, |d| d.display().to_string());
        println!(
            "trial shard {shard}: {written} of {} runs written to {directory}; `merge` them with the other shards",
            sweep.items()
        );
        return Ok(ExitCode::SUCCESS);
    }
    print_reports(&sweep, args.json, args.plot.as_deref(), |index, method| {
        let items = run_items(&sweep, method, 0..sweep.runs, args.record_dir.as_deref())?;
        keep(index, &items)?;
        Ok(report_of(method, &sweep, &items))
    })
}

/// `merge` of trial shards: the report one `trial` process would have printed.
pub fn merge(directories: &[PathBuf], json: bool, plot: Option<&Path>) -> CommandResult {
    let (sweep, items): (TrialSweep, Vec<TrialItem>) = shard::read_results(directories, "trial")?;
    let runs = sweep.runs as usize;
    print_reports(&sweep, json, plot, |index, method| {
        let of_method = items.get(index * runs..(index + 1) * runs).unwrap_or_default();
        Ok(report_of(method, &sweep, of_method))
    })
}

/// Print every method's report in order (with its paired comparisons against the methods before it),
/// then draw the plot if asked. `report` gives the report of method number `index`.
fn print_reports(
    sweep: &TrialSweep,
    json: bool,
    plot: Option<&Path>,
    mut report: impl FnMut(usize, &str) -> Result<TrialReport, Box<dyn std::error::Error + Send + Sync>>,
) -> CommandResult {
    let disturbances = DisturbanceRecord::of(&sweep.disturbances);
    if !json && !disturbances.frozen_benchmark {
        println!("disturbances: {}", disturbances.describe());
    }
    let mut reports: Vec<TrialReport> = Vec::new();
    for (index, method) in sweep.methods.iter().enumerate() {
        let mut report = report(index, method)?;
        report.paired = reports
            .iter()
            .filter_map(|earlier| compare(&earlier.method, &report.runs, &earlier.runs))
            .collect();
        if json {
            println!("{}", serde_json::to_string(&report)?);
        } else {
            print_text(&report);
        }
        reports.push(report);
    }
    if let Some(path) = plot {
        plot_reports(path, &reports)?;
        if !json {
            println!("wrote {}", path.display());
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn print_text(report: &TrialReport) {
    println!(
        "{}: {} runs, {} falls; distance min {:.2} m, median {:.2} m, max {:.2} m",
        report.method,
        report.runs.len(),
        report.falls,
        report.min_m,
        report.median_m,
        report.max_m
    );
    println!("  {}", describe_fall_causes(report));
    for comparison in &report.paired {
        println!("  {}", describe_comparison(comparison));
    }
}

/// The falls and the pushes before them, in a sentence: `of the 3 falls, 2 came within 1.5 s after one
/// push, …`, or that nothing fell.
fn describe_fall_causes(report: &TrialReport) -> String {
    let causes = &report.fall_causes;
    let window = FALL_CAUSE_WINDOW.as_secs_f64();
    let chance = 100.0 * causes.chance_of_a_push_in_the_window;
    if report.falls == 0 {
        return format!(
            "no run fell, so no fall is blamed on a push ({chance:.0} % of the walking time had a push in \
             the {window:.1} s before it)"
        );
    }
    let falls = if report.falls == 1 {
        "the one fall".to_owned()
    } else {
        format!("the {} falls", report.falls)
    };
    format!(
        "of {falls}, {} came within {window:.1} s after one push, {} after two or more ({} at a run's \
         first double push) and {} with no push that close ({chance:.0} % of the walking time lies that \
         soon after a push: the share expected by chance)",
        causes.after_one_push, causes.after_several_pushes, causes.at_first_double_push, causes.without_push,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Command {
        #[command(flatten)]
        trial: TrialArgs,
    }

    #[test]
    fn compare_lists_every_method_in_order() {
        let command = Command::parse_from([
            "trial",
            "--compare",
            "open-loop, hand-tuned,learned:policy.json",
            "--plot",
            "box.png",
        ]);
        assert_eq!(
            command.trial.methods(),
            ["open-loop", "hand-tuned", "learned:policy.json"]
        );
        assert_eq!(command.trial.plot, Some(PathBuf::from("box.png")));
    }

    #[test]
    fn method_and_compare_exclude_each_other_and_one_is_needed() {
        assert!(
            Command::try_parse_from(["trial", "--method", "open-loop", "--compare", "hand-tuned"]).is_err()
        );
        assert!(Command::try_parse_from(["trial"]).is_err());
    }

    #[test]
    fn unknown_methods_are_refused_by_name() {
        let error = method_policy("closed-loop").err().map(|e| e.to_string());
        assert!(error.is_some_and(|message| message.contains("closed-loop")));
        assert!(method_policy("learned:").is_err());
    }

    #[test]
    fn the_box_plot_is_written_with_one_box_per_method() {
        let report = |method: &str, runs: Vec<f64>| TrialReport {
            method: method.to_owned(),
            falls: 1,
            min_m: 0.0,
            median_m: 0.0,
            max_m: 0.0,
            runs,
            seeds: [1, 3],
            details: Vec::new(),
            fall_causes: FallCauses::default(),
            disturbances: DisturbanceRecord::of(&sim::DisturbanceConfig::default()),
            paired: Vec::new(),
        };
        let path = std::env::temp_dir().join(format!("trial-box-{}.png", std::process::id()));
        let reports = [
            report("open-loop", vec![1.0, 2.0, 3.0]),
            report("learned:some/dir/policy_learned.json", vec![2.0, 4.0, 5.0]),
        ];
        plot_reports(&path, &reports).unwrap();
        let bytes = std::fs::read(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"));
        assert_eq!(short_name(&reports[1].method), "learned:policy_learned");
        assert_eq!(axis_name(&reports[1].method), "learned");
        assert_eq!(
            axis_name("hand-tuned:calibration/data/policy_hand_tuned_feet.json"),
            "hand-tuned-feet"
        );
        assert_eq!(axis_name("learned:my_laws.json"), "learned:my_laws");
        assert_eq!(axis_name("open-loop"), "open-loop");
        // A NaN distance is refused, not drawn.
        let bad = [report("open-loop", vec![f64::NAN])];
        assert!(plot_reports(&path, &bad).is_err());
    }

    #[test]
    fn the_comparison_line_names_the_other_method_and_never_prints_p_as_zero() {
        let this: Vec<f64> = (1..=20).map(f64::from).collect();
        let line = describe_comparison(&compare("learned:a/b/policy.json", &this, &[0.0; 20]).unwrap());
        assert!(
            line.starts_with("against learned:policy on the same seeds: farther on 20"),
            "{line}"
        );
        assert!(line.contains("95.9 % interval +6.00 to +15.00 m"), "{line}");
        assert!(line.ends_with("p = 1.9e-6"), "{line}");
        let few = describe_comparison(&compare("open-loop", &[1.0, 2.0], &[2.0, 1.0]).unwrap());
        assert!(
            few.contains("too few seeds") && few.ends_with("p = 1.000"),
            "{few}"
        );
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&[1.0, 2.0, 7.0]), 2.0);
        assert_eq!(median(&[1.0, 2.0, 4.0, 7.0]), 3.0);
    }
}
