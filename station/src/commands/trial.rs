//! `station trial`: repeated lockstep walks with the default disturbances until a fall or the time limit,
//! per correction method — the counterpart of the playback paper's Fig. 8.
//!
//! Every run plays back the shipped walk cycle (the paper's open-loop walk) on flat ground; the methods
//! differ only in the correction policy uploaded to the agent, which runs it itself.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::Args;
use protocol::CorrectionPolicy;
use serde::Serialize;

use super::CommandResult;
use crate::lockstep::LockstepConfig;
use crate::lockstep::walk::{NoCorrection, WalkPlan, run_walk};
use crate::setup::{WalkChoice, station_config};

/// Arguments of `station trial`.
#[derive(Debug, Args)]
pub struct TrialArgs {
    /// `open-loop`, `hand-tuned` or `learned:POLICY`.
    #[arg(long)]
    pub method: String,
    /// Number of runs.
    #[arg(long, default_value_t = 20)]
    pub runs: u32,
    /// Seed of the first run; run k uses seed + k.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Simulated time limit per run, seconds.
    #[arg(long, default_value_t = 120.0)]
    pub limit: f64,
    /// The walk cycle to play back.
    #[arg(long, default_value = "calibration/data/walk_cycles/flat.json")]
    pub walk_cycle: PathBuf,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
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
}

/// The policy a method names.
pub fn method_policy(
    method: &str,
) -> Result<Option<CorrectionPolicy>, Box<dyn std::error::Error + Send + Sync>> {
    match method.split_once(':') {
        None if method == "open-loop" => Ok(None),
        None if method == "hand-tuned" => {
            Ok(Some(calibration::policy::HandTunedPolicy::shipped()?.to_policy()))
        }
        Some(("learned", file)) if !file.is_empty() => Ok(Some(calibration::policy::load_policy(
            std::path::Path::new(file),
        )?)),
        _ => Err(format!("--method {method:?}: expected open-loop, hand-tuned or learned:POLICY").into()),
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

/// Run the trials.
pub fn trials(args: &TrialArgs) -> Result<TrialReport, Box<dyn std::error::Error + Send + Sync>> {
    if args.runs == 0 {
        return Err("--runs must be at least 1".into());
    }
    if !(args.limit.is_finite() && args.limit > 0.0) {
        return Err(format!("--limit {} must be a positive number of seconds", args.limit).into());
    }
    let policy = method_policy(&args.method)?;
    let mut distances = Vec::new();
    let mut falls = 0;
    for run in 0..args.runs {
        let seed = args.seed + u64::from(run);
        let mut station = station_config(&WalkChoice::Playback(args.walk_cycle.clone()))?;
        station.policy = policy.clone();
        let sim = sim::SimConfig {
            seed,
            ..sim::SimConfig::default()
        };
        let config = LockstepConfig {
            sim,
            executor: Default::default(),
            station,
        };
        let plan = WalkPlan::for_duration(Duration::from_secs_f64(args.limit));
        let summary = run_walk(config, &plan, None, &mut NoCorrection)?;
        falls += u32::from(summary.fell);
        distances.push(summary.distance_m.max(0.0));
    }
    let mut sorted = distances.clone();
    sorted.sort_by(f64::total_cmp);
    Ok(TrialReport {
        method: args.method.clone(),
        min_m: sorted[0],
        median_m: median(&sorted),
        max_m: sorted[sorted.len() - 1],
        runs: distances,
        falls,
        seeds: [args.seed, args.seed + u64::from(args.runs) - 1],
    })
}

/// Run `station trial`.
pub fn run(args: TrialArgs) -> CommandResult {
    let report = trials(&args)?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        println!(
            "{}: {} runs, {} falls; distance min {:.2} m, median {:.2} m, max {:.2} m",
            report.method,
            report.runs.len(),
            report.falls,
            report.min_m,
            report.median_m,
            report.max_m
        );
    }
    Ok(ExitCode::SUCCESS)
}
