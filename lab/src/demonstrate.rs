//! `station demonstrate`: record demonstration sessions in lockstep. The scripted demonstrator watches
//! the torso tilt and tilts a virtual pad, whose corrections take the real pad's path and are recorded in
//! sync with the sensor frames (`/station/inputs`), marked as a demonstration session in the log metadata.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::Args;
use control::demonstrator::DemonstratorConfig;

use crate::CommandResult;
use session::disturbances::{DisturbanceArgs, DisturbanceRecord};
use session::lockstep::demonstration::ScriptedDemonstration;
use session::lockstep::walk::{WalkPlan, run_walk};
use session::lockstep::{LockstepConfig, LockstepRecorder};
use session::setup::{Calibration, CalibrationArgs, GaitTiming, WalkChoice};

/// Arguments of `station demonstrate`.
#[derive(Debug, Args)]
pub struct DemonstrateArgs {
    /// Use the scripted demonstrator (the only demonstrator available headless; a real operator
    /// demonstrates from the UI with a pad).
    #[arg(long)]
    pub scripted: bool,
    /// The walk: `playback` (the shipped walk cycle, or the user's `walk_cycle.json` override),
    /// `playback:FILE`, or `gait`.
    #[arg(long, default_value = "playback")]
    pub walk: String,
    /// Simulated seconds per session.
    #[arg(long, default_value_t = 600.0)]
    pub duration: f64,
    /// Seed of the first session.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Sessions to record (each restarts after a fall, with the next seed).
    #[arg(long, default_value_t = 1)]
    pub sessions: u32,
    /// Output directory.
    #[arg(long)]
    pub out: PathBuf,
    /// The demonstrator's reaction delay, milliseconds (a human's is about 200–300 ms).
    #[arg(long, default_value_t = 250)]
    pub reaction_delay_ms: u64,
    /// Handle units per radian of torso roll (default: roll is left alone, see docs/demonstration.md).
    #[arg(long, default_value_t = 0.0)]
    pub roll_gain: f32,
    /// Time constant of the low-pass through which the demonstrator sees the tilt, milliseconds.
    #[arg(long, default_value_t = control::demonstrator::PERCEPTION_TIME_CONSTANT.as_millis() as u64)]
    pub perception_ms: u64,
    /// Handle units per radian of torso pitch.
    #[arg(long, default_value_t = control::demonstrator::PITCH_GAIN)]
    pub pitch_gain: f32,
    /// Torso pitch, rad, beyond which the demonstrator pushes harder (with `--push-gain`).
    #[arg(long, default_value_t = DemonstratorConfig::default().push_threshold)]
    pub push_threshold: f32,
    /// Extra handle units per radian of torso pitch beyond `--push-threshold`.
    #[arg(long, default_value_t = DemonstratorConfig::default().push_gain)]
    pub push_gain: f32,
    /// Handle units per rad/s of torso pitch rate.
    #[arg(long, default_value_t = DemonstratorConfig::default().pitch_rate_gain)]
    pub pitch_rate_gain: f32,
    /// Tilts smaller than this, rad, get no answer.
    #[arg(long, default_value_t = DemonstratorConfig::default().dead_zone)]
    pub dead_zone: f32,
    /// Standard deviation of the hand's tremor, handle units.
    #[arg(long, default_value_t = DemonstratorConfig::default().noise)]
    pub noise: f32,
    /// Time constant of the hand's lag, milliseconds. With `--reaction-delay-ms 0 --noise 0 --hand-ms 0`
    /// the demonstrator is an undelayed law on the pad path, a way to try a law before demonstrating it.
    #[arg(long, default_value_t = DemonstratorConfig::default().hand_time_constant.as_millis() as u64)]
    pub hand_ms: u64,
    /// Demonstrate with the teacher who sees the robot (`lab::teacher`: the simulator's true centre of
    /// mass, with a human's delay and noise, correcting with foot placement and hips) in repeated rounds,
    /// learning a policy after each (`lab::rounds`). Policies, `rounds.json` and `rounds.png` go to `--out`.
    #[arg(long, conflicts_with = "scripted")]
    pub teacher: bool,
    /// With `--teacher`: rounds of demonstration and learning (round 0 on the open-loop walk).
    #[arg(long, default_value_t = 1, requires = "teacher")]
    pub rounds: u32,
    /// With `--teacher`: first development trial seed each round's policy is evaluated on.
    #[arg(long, default_value_t = 101, requires = "teacher")]
    pub evaluation_seed: u64,
    /// With `--teacher`: evaluation runs per round.
    #[arg(long, default_value_t = 10, requires = "teacher")]
    pub evaluation_runs: u32,
    /// With `--teacher`: time limit of each evaluation run, simulated seconds.
    #[arg(long, default_value_t = 120.0, requires = "teacher")]
    pub evaluation_limit: f64,
    /// With `--teacher`: pair each label with the robot's reading this long before it (0: in sync).
    #[arg(long, default_value_t = 0, requires = "teacher")]
    pub pairing_lag_ms: u64,
    /// With `--teacher`: fraction of the capture-point displacement the teacher steps, forward.
    #[arg(long, default_value_t = 1.0, requires = "teacher")]
    pub forward_gain: f64,
    /// With `--teacher`: the same, sideways.
    #[arg(long, default_value_t = 1.0, requires = "teacher")]
    pub sideways_gain: f64,
    /// The pushes and actuation errors; the defaults are the frozen benchmark's profile.
    #[command(flatten)]
    pub disturbances: DisturbanceArgs,
    /// The gait database and terrain model; default: the user's overrides, else the embedded ones.
    #[command(flatten)]
    pub calibration: CalibrationArgs,
}

/// Run `station demonstrate`.
pub fn run(args: DemonstrateArgs) -> CommandResult {
    if args.teacher {
        return run_teacher(&args);
    }
    if !args.scripted {
        return Err(
            "headless demonstrations need --scripted; demonstrate with a pad from the operator UI".into(),
        );
    }
    if !(args.duration.is_finite() && args.duration > 0.0) {
        return Err(format!(
            "--duration {} must be a positive number of seconds",
            args.duration
        )
        .into());
    }
    let walk = WalkChoice::parse(&args.walk)?;
    let disturbances = args.disturbances.config()?;
    let calibration = Calibration::load(&args.calibration)?;
    std::fs::create_dir_all(&args.out).map_err(|error| format!("{}: {error}", args.out.display()))?;
    for session_index in 0..args.sessions.max(1) {
        let seed = args.seed + u64::from(session_index);
        let station = calibration.station_config_at(&walk, GaitTiming::Ordinary)?;
        let config = LockstepConfig::with_simulator(sim::Course::flat(), seed, station)
            .with_disturbances(disturbances)
            .with_imu_calibrated()?;
        let mut session = logs::SessionInfo::new("lockstep-demonstration", "sim").with_seed(seed);
        session.extra.insert("demonstrator".into(), "scripted".into());
        session.extra.insert("walk".into(), args.walk.clone());
        DisturbanceRecord::note_in(&disturbances, &mut session);
        let path = args.out.join(format!("demonstration_seed{seed:04}.mcap"));
        let recorder = LockstepRecorder::create(&path, &session, &config.station)?;
        let mut demonstrator = ScriptedDemonstration::new(DemonstratorConfig {
            seed,
            reaction_delay: Duration::from_millis(args.reaction_delay_ms),
            roll_gain: args.roll_gain,
            pitch_gain: args.pitch_gain,
            perception_time_constant: Duration::from_millis(args.perception_ms),
            push_threshold: args.push_threshold,
            push_gain: args.push_gain,
            pitch_rate_gain: args.pitch_rate_gain,
            dead_zone: args.dead_zone,
            noise: args.noise,
            hand_time_constant: Duration::from_millis(args.hand_ms),
        })?;
        let plan = WalkPlan::for_duration(Duration::from_secs_f64(args.duration));
        let summary = run_walk(config, &plan, Some(recorder), &mut demonstrator)?;
        println!(
            "{}: {:.1} s demonstrated, {:.2} m{}",
            path.display(),
            summary.duration_s,
            summary.distance_m,
            if summary.fell { ", ended in a fall" } else { "" }
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// `--teacher`: rounds of teaching and learning.
fn run_teacher(args: &DemonstrateArgs) -> CommandResult {
    if !(args.duration.is_finite() && args.duration > 0.0) {
        return Err(format!(
            "--duration {} must be a positive number of seconds",
            args.duration
        )
        .into());
    }
    if !(args.evaluation_limit.is_finite() && args.evaluation_limit > 0.0) {
        return Err(format!(
            "--evaluation-limit {} must be a positive number of seconds",
            args.evaluation_limit
        )
        .into());
    }
    for (flag, value) in [
        ("--forward-gain", args.forward_gain),
        ("--sideways-gain", args.sideways_gain),
    ] {
        if !(value.is_finite() && (0.0..=5.0).contains(&value)) {
            return Err(format!("{flag} {value} must be between 0 and 5").into());
        }
    }
    if args.walk != "playback" {
        return Err("--teacher plays back the shipped walk cycle; leave --walk at its default".into());
    }
    let calibration = Calibration::load(&args.calibration)?;
    let plan = crate::rounds::RoundsPlan {
        rounds: args.rounds,
        sessions: args.sessions,
        duration: Duration::from_secs_f64(args.duration),
        seed: args.seed,
        evaluation_seeds: (args.evaluation_seed, args.evaluation_runs.max(1)),
        evaluation_limit: Duration::from_secs_f64(args.evaluation_limit),
        pairing_lag: Duration::from_millis(args.pairing_lag_ms),
        teacher: crate::teacher::TeacherConfig {
            reaction_delay: Duration::from_millis(args.reaction_delay_ms),
            forward_gain: args.forward_gain,
            sideways_gain: args.sideways_gain,
            hand_time_constant: Duration::from_millis(args.hand_ms),
            ..crate::teacher::TeacherConfig::default()
        },
        disturbances: args.disturbances.config()?,
        out: args.out.clone(),
    };
    crate::rounds::run_rounds(&plan, &calibration)?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Command {
        #[command(flatten)]
        demonstrate: DemonstrateArgs,
    }

    #[test]
    fn the_disturbance_flags_reach_the_session_metadata() {
        let out = std::env::temp_dir().join(format!("demonstrate-flags-{}", std::process::id()));
        let command = Command::parse_from([
            "demonstrate",
            "--scripted",
            "--duration",
            "0.5",
            "--seed",
            "7",
            "--push-rate",
            "0",
            "--push-impulse",
            "0.5",
            "--out",
            out.to_str().unwrap(),
        ]);
        run(command.demonstrate).unwrap();
        let info = logs::info(&out.join("demonstration_seed0007.mcap")).unwrap();
        std::fs::remove_dir_all(&out).unwrap();
        let session = info
            .metadata
            .iter()
            .find(|entry| entry.name == "session")
            .unwrap();
        let disturbances = &session.values["disturbances"];
        assert!(
            disturbances.starts_with("pushes 0.0000/s of 0.500 N·s"),
            "{disturbances}"
        );
        assert!(!disturbances.contains("frozen"), "{disturbances}");
    }
}
