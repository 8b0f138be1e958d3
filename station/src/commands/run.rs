//! `station run`: a headless session, lockstep by default.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, SystemTime};

use clap::Args;

use super::{CommandResult, not_available};
use crate::lockstep::walk::{NoCorrection, WalkPlan, run_walk};
use crate::lockstep::{LockstepConfig, LockstepRecorder};
use crate::setup::{WalkChoice, station_config};

/// Arguments of `station run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The walk: `gait` or `playback:FILE`.
    #[arg(long, default_value = "gait")]
    pub walk: String,
    /// Terrain course, e.g. `uphill:4` or `flat:1.0,uphill:4:1.5,flat:1.0`.
    #[arg(long, default_value = "flat")]
    pub terrain: String,
    /// Simulated seconds to walk.
    #[arg(long, default_value_t = 60.0)]
    pub duration: f64,
    /// Seed of the simulator noise and disturbances.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Use the real-time loopback link instead of lockstep.
    #[arg(long)]
    pub realtime: bool,
    /// Record to this MCAP file instead of the default log directory.
    #[arg(long, value_name = "PATH")]
    pub record: Option<PathBuf>,
    /// Do not record.
    #[arg(long, conflicts_with = "record")]
    pub no_record: bool,
    /// Print one JSON object at the end.
    #[arg(long)]
    pub json: bool,
}

/// Run `station run`.
pub fn run(args: RunArgs) -> CommandResult {
    if args.realtime {
        return not_available("run --realtime");
    }
    if !(args.duration.is_finite() && args.duration > 0.0) {
        return Err(format!(
            "--duration {} must be a positive number of seconds",
            args.duration
        )
        .into());
    }
    let walk = WalkChoice::parse(&args.walk)?;
    let course = sim::Course::parse(&args.terrain)?;
    let sim = sim::SimConfig {
        course,
        seed: args.seed,
        ..sim::SimConfig::default()
    };
    let config = LockstepConfig {
        sim,
        executor: Default::default(),
        station: station_config(&walk)?,
    };
    let recorder = if args.no_record {
        None
    } else {
        let session = logs::SessionInfo::new("lockstep", "sim").with_seed(args.seed);
        let path = match args.record {
            Some(path) => path,
            None => logs::default_log_path(&session, SystemTime::now())?,
        };
        Some(LockstepRecorder::create(&path, &session, &config.station)?)
    };
    let summary = run_walk(
        config,
        &WalkPlan::for_duration(Duration::from_secs_f64(args.duration)),
        recorder,
        &mut NoCorrection,
    )?;
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    } else {
        println!(
            "walked {:.2} m in {:.1} s{}; {} gait switches; log {}",
            summary.distance_m,
            summary.duration_s,
            summary
                .fall_time_s
                .map_or(String::new(), |t| format!(", fell at {t:.1} s")),
            summary.gait_switches,
            summary
                .log
                .as_ref()
                .map_or("not recorded".into(), |p| p.display().to_string()),
        );
    }
    Ok(ExitCode::SUCCESS)
}
