//! `station run`: a headless session, lockstep by default.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, SystemTime};

use clap::Args;

use super::disturbances::{DisturbanceArgs, DisturbanceRecord};
use super::{CommandResult, UsageError};
use crate::lockstep::walk::{NoCorrection, WalkPlan, WalkSummary, run_walk};
use crate::lockstep::{LockstepConfig, LockstepRecorder};
use crate::setup::{Calibration, WalkChoice};

/// Arguments of `station run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The walk: `gait`, `playback` (the shipped walk cycle, or the user's override) or `playback:FILE`.
    #[arg(long, default_value = "gait")]
    pub walk: String,
    /// Terrain course, e.g. `uphill:4` or `flat:1.0,uphill:4:1.5,flat:1.0`.
    #[arg(long, visible_alias = "course", default_value = "flat", value_parser = super::course)]
    pub terrain: String,
    /// Gait timing: `ordinary` (the 0.8 s walk of the gait database) or `paper` (the TDSM paper's 12.8 s
    /// period, the timing the shipped terrain model is trained at, so recognition switches gaits).
    #[arg(long, value_enum, default_value_t = Timing::Ordinary)]
    pub timing: Timing,
    /// The gait database and terrain model (lockstep only; default: the user's overrides, else the
    /// embedded ones, see docs/calibration.md).
    #[command(flatten)]
    pub calibration: crate::setup::CalibrationArgs,
    /// Decision threshold (evidence in natural-log units) instead of the default.
    #[arg(long)]
    pub decider_threshold: Option<f64>,
    /// Most evidence one phase adds, instead of the default (must stay below the threshold).
    #[arg(long)]
    pub decider_cap: Option<f64>,
    /// Phases after a switch during which no other switch happens, instead of the default.
    #[arg(long)]
    pub decider_dwell: Option<u32>,
    /// Peak horizontal angular rate (rad/s) above which a phase adds no evidence, instead of the
    /// default; 0 turns the gate off.
    #[arg(long)]
    pub decider_disturbance_rate: Option<f64>,
    /// Phases after a disturbed one that are held too, instead of the default.
    #[arg(long)]
    pub decider_disturbance_hold: Option<u32>,
    /// Simulated seconds to walk (wall-clock seconds with `--realtime`): a positive number.
    #[arg(long, default_value_t = 60.0, value_parser = super::positive_seconds, allow_negative_numbers = true)]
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
    /// Draw the terrain timeline (truth under the stance foot, per-slot estimate and confidence,
    /// decision, active gait, fall) over distance walked to this PNG (lockstep only).
    #[arg(long, value_name = "PNG")]
    pub plot: Option<PathBuf>,
    /// Overwrite the `--plot` file if it exists (refused otherwise, before the run).
    #[arg(long)]
    pub force: bool,
    /// Dwell after a switch in seconds of walking, instead of the model's (overrides --decider-dwell).
    #[arg(long)]
    pub decider_dwell_seconds: Option<f64>,
    /// The simulator's pushes and actuation errors; the defaults are the frozen benchmark's profile.
    #[command(flatten)]
    pub disturbances: DisturbanceArgs,
}

/// Which gait timing `station run` walks (the operator session's `--timing` too).
pub use crate::setup::GaitTiming as Timing;

/// `station run --realtime`: the live loop on the wall clock against the loopback simulator
/// (`runtime::headless`), with the shipped gaits at `--timing`.
fn realtime(args: &RunArgs) -> CommandResult {
    let lockstep_only = [
        (args.walk != "gait", "--walk playback:FILE"),
        (args.calibration.tdsm_model.is_some(), "--tdsm-model/--model"),
        (args.calibration.gait_database.is_some(), "--gait-database"),
        (args.plot.is_some(), "--plot"),
        (
            args.decider_threshold.is_some()
                || args.decider_cap.is_some()
                || args.decider_dwell.is_some()
                || args.decider_disturbance_rate.is_some()
                || args.decider_disturbance_hold.is_some()
                || args.decider_dwell_seconds.is_some(),
            "--decider-*",
        ),
    ];
    if let Some((_, option)) = lockstep_only.iter().find(|(given, _)| *given) {
        return Err(UsageError::boxed(format!(
            "{option} is a lockstep option and does nothing with --realtime, which walks the gaits of \
             the user's calibration directory or the embedded ones on the loopback simulator"
        )));
    }
    let report = crate::runtime::headless::run_realtime(&crate::runtime::headless::RealtimeRun {
        course: sim::Course::parse(&args.terrain)?,
        seed: args.seed,
        duration: Duration::from_secs_f64(args.duration),
        record_path: args.record.clone(),
        record: !args.no_record,
        timing: args.timing,
        disturbances: args.disturbances.config()?,
    })?;
    if args.json {
        println!("{}", serde_json::to_string(&report)?);
    } else {
        println!(
            "walked {:.2} m in {:.1} s of wall-clock time{}; {} gait switches; terrain estimate {}; agent {} cycles, {} missed; RTT p99 {}; log {}",
            report.distance_m,
            report.duration_s,
            if report.fell { ", fell" } else { "" },
            report.gait_switches,
            report.terrain_estimate.as_deref().unwrap_or("none"),
            report.agent_cycles,
            report.missed_cycles,
            report
                .round_trip_p99_ms
                .map_or("unknown".to_owned(), |ms| format!("{ms:.2} ms")),
            report
                .log
                .as_ref()
                .map_or("not recorded".into(), |path| path.display().to_string()),
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// Draws `--plot`'s timeline PNG: given by `main`, because the plotting lives in the lab, which nothing
/// but the command line may import (`ci/dependency_guard.py`).
pub type TimelinePlotter =
    fn(&Path, &str, &WalkSummary) -> Result<(), Box<dyn std::error::Error + Send + Sync>>;

/// Run `station run`.
pub fn run(args: RunArgs, plot_timeline: TimelinePlotter) -> CommandResult {
    if !(args.duration.is_finite() && args.duration > 0.0) {
        return Err(UsageError::boxed(format!(
            "--duration {}: expected a positive number of seconds",
            args.duration
        )));
    }
    if args.realtime {
        return realtime(&args);
    }
    if let Some(path) = &args.plot {
        session::output::check_new_output(path, "--plot", args.force)?;
    }
    let walk = WalkChoice::parse(&args.walk)?;
    let course = sim::Course::parse(&args.terrain)?;
    let disturbances = args.disturbances.config()?;
    let sim = sim::SimConfig {
        course,
        seed: args.seed,
        disturbances,
        ..sim::SimConfig::default()
    };
    let mut station = Calibration::load(&args.calibration)?.station_config_at(&walk, args.timing)?;
    if let Some(terrain) = station.terrain.as_mut() {
        let decider = &mut terrain.decider;
        decider.evidence_threshold = args.decider_threshold.unwrap_or(decider.evidence_threshold);
        decider.evidence_cap = args.decider_cap.unwrap_or(decider.evidence_cap);
        decider.dwell_phases = args.decider_dwell.unwrap_or(decider.dwell_phases);
        if args.decider_dwell.is_some() {
            decider.dwell_seconds = None;
        }
        if let Some(seconds) = args.decider_dwell_seconds {
            decider.dwell_seconds = Some(seconds);
        }
        if let Some(limit) = args.decider_disturbance_rate {
            decider.disturbance_rate_limit = (limit != 0.0).then_some(limit);
        }
        decider.disturbance_hold_phases = args
            .decider_disturbance_hold
            .unwrap_or(decider.disturbance_hold_phases);
        decider
            .validate()
            .map_err(|error| format!("--decider-*: {error}"))?;
    }
    // The simulated robot of this seed is calibrated on a level floor before it walks, as a real one is
    // in the lab; its offsets are recorded with the station's configuration.
    let config = LockstepConfig {
        sim,
        executor: Default::default(),
        station,
    }
    .with_imu_calibrated()?;
    if let Some(imu) = &config.station.imu_calibration {
        let (a, angles) = (imu.accelerometer_offset, imu.angle_offset);
        eprintln!(
            "station: IMU calibration: the simulated robot of seed {} stood on a level floor first \
             (accelerometer offset {:+.3}, {:+.3}, {:+.3} m/s², angles roll {:+.2}° pitch {:+.2}°)",
            args.seed,
            a.x,
            a.y,
            a.z,
            f64::from(angles.roll).to_degrees(),
            f64::from(angles.pitch).to_degrees()
        );
    }
    let recorder = if args.no_record {
        None
    } else {
        let mut session = logs::SessionInfo::new("lockstep", "sim").with_seed(args.seed);
        DisturbanceRecord::note_in(&disturbances, &mut session);
        let path = match args.record {
            Some(path) => path,
            None => logs::default_log_path(&session, SystemTime::now())?,
        };
        Some(LockstepRecorder::create(&path, &session, &config.station)?)
    };
    let terrain_unavailable = config.station.terrain_unavailable.clone();
    let summary = run_walk(
        config,
        &WalkPlan::standing_first(Duration::from_secs_f64(args.duration)),
        recorder,
        &mut NoCorrection,
    )?;
    if let Some(path) = &args.plot {
        let title = format!(
            "station run --timing {} --course {} --seed {} ({:.0} s)",
            args.timing, args.terrain, args.seed, summary.duration_s
        );
        plot_timeline(path, &title, &summary)?;
        eprintln!("wrote {}", path.display());
    }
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
        if let Some(reason) = &terrain_unavailable {
            println!("terrain: recognition off: {reason}");
        }
        if let Some(online) = &summary.online {
            let delays = terrain_delays(&summary.timeline);
            println!(
                "terrain: {} slots, {:.2} % classified right (truth under the stance foot), decision right {:.2} %, {} switches ({} false), delays {}, {} missed",
                online.phases,
                100.0 * online.estimate_rate(),
                100.0 * online.decisions_correct as f64 / online.phases.max(1) as f64,
                online.switches,
                online.false_switches,
                delays,
                online.missed
            );
        }
        for switch in &summary.decisions {
            println!(
                "  {:.1} s (period {}, slot {}): decided {} on {} at {:.2} m",
                switch.time_s, switch.cycle, switch.phase, switch.decision, switch.actual, switch.distance_m
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// The run's detection delays in slots, seconds and metres walked, for a person.
fn terrain_delays(timeline: &[crate::lockstep::walk::SlotRecord]) -> String {
    let slots: Vec<control::terrain::TimedSlot> = timeline
        .iter()
        .map(|record| control::terrain::TimedSlot {
            phase: control::terrain::OnlinePhase {
                actual: record.actual,
                estimate: record.estimate,
                decision: record.decision,
            },
            time_s: record.time_s,
            distance_m: record.distance_m,
            odometry_m: record.odometry_m,
        })
        .collect();
    let delays = control::terrain::detection_delays(&slots);
    if delays.is_empty() {
        return "none".into();
    }
    delays
        .iter()
        .map(|delay| {
            format!(
                "{} slots ({:.2} s, {:.3} m)",
                delay.slots, delay.seconds, delay.metres
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}
