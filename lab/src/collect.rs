//! `station collect`: record terrain data sets in the lockstep simulator, one MCAP log per set, labelled
//! from the simulator's ground truth (`/sim/ground_truth`).
//!
//! The walks use the TDSM paper's timing (12.8 s period, 32 phases, Table 2 stride), and each set can be
//! walked with any gait of the database, because the IMU signature of a slope depends on the active gait.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::Args;
use protocol::GaitTag;

use crate::CommandResult;
use control::station::OperatorEvent;
use session::lockstep::walk::{NoCorrection, WalkPlan, run_walk};
use session::lockstep::{LockstepConfig, LockstepRecorder};
use session::setup::{Calibration, CalibrationArgs, GaitTiming, WalkChoice, gait_tag};

/// Arguments of `station collect`.
#[derive(Debug, Args)]
pub struct CollectArgs {
    /// Terrains, e.g. `flat,uphill:4,downhill:4`.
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
    /// The gait database whose `flat-paper`, `uphill-paper` and `downhill-paper` entries are walked (for
    /// tuning those entries), and the terrain model; default: the user's overrides, else the embedded ones.
    #[command(flatten)]
    pub calibration: CalibrationArgs,
}

/// Run `station collect`.
pub fn run(args: CollectArgs) -> CommandResult {
    let terrains: Vec<&str> = args
        .terrains
        .split(',')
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
    let calibration = Calibration::load(&args.calibration)?;
    std::fs::create_dir_all(&args.out).map_err(|error| format!("{}: {error}", args.out.display()))?;
    let mut index = 0u64;
    let mut failures = 0u32;
    for terrain in &terrains {
        for gait in &gaits {
            for set in 0..args.sets {
                let seed = args.seed + index;
                index += 1;
                let name = format!(
                    "{}_{}gait_set{set:02}.mcap",
                    terrain.replace(':', ""),
                    gait_name(*gait)
                );
                let path = args.out.join(name);
                let summary = collect_one(terrain, *gait, &calibration, seed, args.periods, &path)?;
                let status = if summary.fell { "FELL" } else { "ok" };
                if summary.fell {
                    failures += 1;
                }
                println!(
                    "{status} {} ({} gait, seed {seed}): {:.1} s, {:.2} m",
                    path.display(),
                    gait_name(*gait),
                    summary.duration_s,
                    summary.distance_m
                );
            }
        }
    }
    println!(
        "{index} data sets in {}; {failures} ended in a fall",
        args.out.display()
    );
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
    seed: u64,
    periods: u32,
    path: &std::path::Path,
) -> Result<session::lockstep::walk::WalkSummary, Box<dyn std::error::Error + Send + Sync>> {
    let station = calibration.station_config_at(&WalkChoice::Gait, GaitTiming::Paper)?;
    let period = station.gaits.flat.period_seconds();
    let config = LockstepConfig::with_simulator(sim::Course::parse(terrain)?, seed, station);
    let mut session = logs::SessionInfo::new("lockstep-collect", "sim").with_seed(seed);
    session.extra.insert("terrain".into(), terrain.into());
    session.extra.insert("gait".into(), gait_name(gait).into());
    let recorder = LockstepRecorder::create(path, &session, &config.station)?;
    let plan = WalkPlan {
        duration: Duration::from_secs_f64(
            session::lockstep::walk::WALK_AFTER.as_secs_f64() + period * (f64::from(periods) + 1.0),
        ),
        periods: Some(u64::from(periods)),
        setup: vec![OperatorEvent::ForceGait(gait)],
    };
    run_walk(config, &plan, Some(recorder), &mut NoCorrection)
}
