//! `station collect`: record terrain data sets in the lockstep simulator, one MCAP log per set, labelled
//! from the simulator's ground truth (`/sim/ground_truth`).
//!
//! The walks use the TDSM paper's timing by default (12.8 s period, 32 phases, Table 2 stride) or, with
//! `--timing ordinary`, the operator's 0.8 s walk; each set can be walked with any gait of the database at
//! that timing, because the IMU signature of a slope depends on the active gait.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::Args;
use protocol::GaitTag;
use serde::{Deserialize, Serialize};

use crate::CommandResult;
use crate::shard::{self, ShardArgs};
use control::station::OperatorEvent;
use session::lockstep::walk::{NoCorrection, STAND_TO_LEARN_BIAS, WalkPlan, run_walk};

use crate::progress::Progress;
use session::lockstep::{LockstepConfig, LockstepRecorder};
use session::setup::{Calibration, CalibrationArgs, GaitTiming, WalkChoice, gait_tag};

/// Arguments of `station collect`.
#[derive(Debug, Args)]
pub struct CollectArgs {
    /// Terrains, e.g. `flat,uphill:4,downhill:4`; separate them with `;` instead when a terrain is a
    /// course of several segments (`flat:1,uphill:4;flat:1,downhill:4`).
    #[arg(long, default_value = "flat,uphill:4,downhill:4")]
    pub terrains: String,
    /// Gaits of the database to walk each terrain with, e.g. `flat` or `flat,uphill,downhill`.
    #[arg(long, default_value = "flat,uphill,downhill")]
    pub gaits: String,
    /// Data sets per terrain and gait.
    #[arg(long, default_value_t = 10)]
    pub sets: u32,
    /// Walk periods per data set.
    #[arg(long, default_value_t = 10)]
    pub periods: u32,
    /// Seed of the first set; set k uses seed + k.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output directory for the MCAP logs.
    #[arg(long)]
    pub out: PathBuf,
    /// Overwrite data sets that exist in `--out` already (refused otherwise, before any walk).
    #[arg(long)]
    pub force: bool,
    /// Gait timing: `paper` (the `-paper` entries, 12.8 s) or `ordinary` (the 0.8 s walk).
    #[arg(long, value_enum, default_value_t = GaitTiming::Paper)]
    pub timing: GaitTiming,
    /// Walk with the robot core's balance stabiliser on (`BalanceConfig::default()`; off as shipped,
    /// docs/experiments/walk-balance.md), to collect data of the stabilised walk.
    #[arg(long)]
    pub balance: bool,
    /// The gait database whose `flat-paper`, `uphill-paper` and `downhill-paper` entries are walked (for
    /// tuning those entries), and the terrain model; default: the user's overrides, else the embedded ones.
    #[command(flatten)]
    pub calibration: CalibrationArgs,
    /// Record one shard of the data sets and keep each one's summary for `merge` (docs/lab.md).
    #[command(flatten)]
    pub shard: ShardArgs,
}

/// Everything that decides which data sets a collection records: every shard of one collection must have
/// the same.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CollectSweep {
    /// The terrains, in order.
    pub terrains: Vec<String>,
    /// The gaits each terrain is walked with, in order.
    pub gaits: Vec<GaitTag>,
    /// Data sets per terrain and gait.
    pub sets: u32,
    /// Walk periods per data set.
    pub periods: u32,
    /// Seed of the first set.
    pub seed: u64,
    /// Where the logs go.
    pub out: PathBuf,
    /// The gait database file, when not the user's or the embedded one.
    pub gait_database: Option<PathBuf>,
    /// The terrain model file, when not the user's or the embedded one.
    pub tdsm_model: Option<PathBuf>,
    /// The gait timing walked (shards written before the field existed walked the paper's).
    #[serde(default = "paper_timing")]
    pub timing: TimingName,
    /// Whether the robot core's balance stabiliser ran (shards written before the field existed: off).
    #[serde(default)]
    pub balance: bool,
}

/// A gait timing as a collection's sweep records it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TimingName {
    /// The 0.8 s walk.
    Ordinary,
    /// The paper's 12.8 s walk.
    Paper,
}

fn paper_timing() -> TimingName {
    TimingName::Paper
}

impl TimingName {
    fn of(timing: GaitTiming) -> TimingName {
        match timing {
            GaitTiming::Ordinary => TimingName::Ordinary,
            GaitTiming::Paper => TimingName::Paper,
        }
    }
}

/// One recorded data set, as the report lists it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CollectItem {
    /// The log.
    pub path: PathBuf,
    /// The gait it was walked with.
    pub gait: String,
    /// Its seed.
    pub seed: u64,
    /// Whether the robot fell.
    pub fell: bool,
    /// Simulated time walked, s.
    pub duration_s: f64,
    /// Distance walked, m.
    pub distance_m: f64,
}

impl CollectItem {
    fn line(&self) -> String {
        format!(
            "{} {} ({} gait, seed {}): {:.1} s, {:.2} m",
            if self.fell { "FELL" } else { "ok" },
            self.path.display(),
            self.gait,
            self.seed,
            self.duration_s,
            self.distance_m
        )
    }
}

fn summary_line(sweep: &CollectSweep, items: &[CollectItem]) -> String {
    format!(
        "{} data sets in {}; {} ended in a fall",
        items.len(),
        sweep.out.display(),
        items.iter().filter(|item| item.fell).count()
    )
}

/// `merge` of collection shards: the lines one `collect` process would have printed.
pub fn merge(directories: &[PathBuf]) -> CommandResult {
    let (sweep, items): (CollectSweep, Vec<CollectItem>) = shard::read_results(directories, "collect")?;
    for item in &items {
        println!("{}", item.line());
    }
    println!("{}", summary_line(&sweep, &items));
    Ok(ExitCode::SUCCESS)
}

/// Run `station collect`.
pub fn run(args: CollectArgs) -> CommandResult {
    let separator = if args.terrains.contains(';') { ';' } else { ',' };
    let terrains: Vec<&str> = args
        .terrains
        .split(separator)
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .collect();
    let gaits = args
        .gaits
        .split(',')
        .map(gait_tag)
        .collect::<Result<Vec<GaitTag>, _>>()?;
    for terrain in &terrains {
        sim::Course::parse(terrain)?;
    }
    if args.sets == 0 || args.periods == 0 {
        return Err("--sets and --periods must be at least 1".into());
    }
    args.shard.check()?;
    let sweep = CollectSweep {
        terrains: terrains.iter().map(|terrain| (*terrain).to_owned()).collect(),
        gaits,
        sets: args.sets,
        periods: args.periods,
        seed: args.seed,
        out: args.out.clone(),
        gait_database: args.calibration.gait_database.clone(),
        tdsm_model: args.calibration.tdsm_model.clone(),
        timing: TimingName::of(args.timing),
        balance: args.balance,
    };
    let total = sweep.terrains.len() as u64 * sweep.gaits.len() as u64 * u64::from(sweep.sets);
    let shard = args.shard.shard;
    let calibration = Calibration::load(&args.calibration)?;
    std::fs::create_dir_all(&args.out).map_err(|error| format!("{}: {error}", args.out.display()))?;
    // Every data set this process records, in order, checked before the first walk: an hour-long
    // collection must not end by overwriting yesterday's.
    let mut planned = Vec::new();
    let mut index = 0u64;
    for terrain in &sweep.terrains {
        for gait in &sweep.gaits {
            for set in 0..sweep.sets {
                let number = index;
                index += 1;
                if !shard.takes(number) {
                    continue;
                }
                let name = format!(
                    "{}_{}gait_set{set:02}.mcap",
                    terrain.replace(':', ""),
                    gait_name(*gait)
                );
                let path = args.out.join(name);
                crate::output::check_new_output(&path, "--out", args.force)?;
                planned.push((terrain, *gait, number, path));
            }
        }
    }
    let progress = Progress::new(planned.len() as u64, "collect");
    let mut items = Vec::new();
    for (terrain, gait, number, path) in planned {
        let seed = sweep.seed + number;
        let summary = collect_one(terrain, gait, &calibration, args.timing, seed, &sweep, &path)?;
        let item = CollectItem {
            path,
            gait: gait_name(gait).to_owned(),
            seed,
            fell: summary.fell,
            duration_s: summary.duration_s,
            distance_m: summary.distance_m,
        };
        progress.println(item.line());
        progress.tick(format!("{} seed {seed}", item.gait));
        if let Some(directory) = &args.shard.results {
            shard::write_result(directory, "collect", &sweep, total, number, &item)?;
        }
        items.push(item);
    }
    progress.finish();
    if shard.is_whole() {
        println!("{}", summary_line(&sweep, &items));
    } else {
        println!(
            "collect shard {shard}: {} of {total} data sets recorded; `merge` them with the other shards",
            items.len()
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn gait_name(tag: GaitTag) -> &'static str {
    match tag {
        GaitTag::Uphill => "uphill",
        GaitTag::Downhill => "downhill",
        GaitTag::Flat => "flat",
        GaitTag::None | GaitTag::Custom => "custom",
    }
}

fn collect_one(
    terrain: &str,
    gait: GaitTag,
    calibration: &Calibration,
    timing: GaitTiming,
    seed: u64,
    sweep: &CollectSweep,
    path: &std::path::Path,
) -> Result<session::lockstep::walk::WalkSummary, Box<dyn std::error::Error + Send + Sync>> {
    let (periods, balance) = (sweep.periods, sweep.balance);
    let station = calibration.station_config_at(&WalkChoice::Gait, timing)?;
    let period = station.gaits.flat.period_seconds();
    let mut config = LockstepConfig::with_simulator(sim::Course::parse(terrain)?, seed, station);
    if balance {
        config.executor.balance = control::walk::BalanceConfig::default();
    }
    // The robot of this seed is calibrated on a level floor first; the log records the offsets, and
    // training takes them out as the station does online.
    let config = config.with_imu_calibrated()?;
    let mut session = logs::SessionInfo::new("lockstep-collect", "sim").with_seed(seed);
    session
        .extra
        .insert("balance".into(), if balance { "on" } else { "off" }.into());
    session.extra.insert("terrain".into(), terrain.into());
    session.extra.insert("gait".into(), gait_name(gait).into());
    let recorder = LockstepRecorder::create(path, &session, &config.station)?;
    let plan = WalkPlan {
        duration: Duration::from_secs_f64(
            STAND_TO_LEARN_BIAS.as_secs_f64() + period * (f64::from(periods) + 1.0),
        ),
        periods: Some(u64::from(periods)),
        setup: vec![OperatorEvent::ForceGait(gait)],
        // Ten periods at the paper's timing are 128 s: with no bias learned the robot would turn by up to
        // 2.6 rad in a set and walk across the slope it is recording.
        walk_after: Some(STAND_TO_LEARN_BIAS),
    };
    run_walk(config, &plan, Some(recorder), &mut NoCorrection)
}
