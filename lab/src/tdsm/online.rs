//! `station tdsm online`: walk every course × seed of one pre-registered set (`lab/evaluation/terrain.json`)
//! in lockstep, pushes on, and score terrain recognition per run and overall.
//!
//! The set is named on the command line and printed with every figure, so a development figure can
//! never pass for a test one. The test set is refused without `--report-test-set`: it is run only to
//! report, after every choice was made on development runs (docs/experiments/terrain-preregistration.md).
//! Beside the TDSM model, the conventional (N = 1) network stored in the same model file classifies the
//! very same frames as a shadow that does not steer the gait, and is scored the same way.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use clap::{Args, ValueEnum};
use control::terrain::{
    DeciderConfig, DetectionDelay, OnlinePhase, OnlineScore, RecognitionEvent, TerrainRecognizer, TimedSlot,
    debounce_truth, detection_delays, quantile,
};
use protocol::SensorFrame;
use serde::{Deserialize, Serialize};
use session::lockstep::LockstepConfig;
use session::lockstep::walk::{Corrector, SlotRecord, TRUTH_MINIMUM_RUN, WalkPlan, WalkSummary, run_walk};
use session::setup::{Calibration, CalibrationArgs, GaitTiming, WalkChoice};

use crate::CommandResult;

/// Which half of the pre-registration to walk.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SetName {
    /// Everything that may be tuned on.
    Development,
    /// Reported only, never tuned on.
    Test,
}

impl SetName {
    fn label(self) -> &'static str {
        match self {
            SetName::Development => "DEVELOPMENT",
            SetName::Test => "TEST",
        }
    }
}

/// Arguments of `station tdsm online`.
#[derive(Debug, Args)]
pub struct OnlineArgs {
    /// Which set of the evaluation file to walk.
    #[arg(long, value_enum)]
    pub set: SetName,
    /// The pre-registration file.
    #[arg(long, default_value = "lab/evaluation/terrain.json")]
    pub evaluation: PathBuf,
    /// Gait timing: the courses and gaits of `ordinary` (0.8 s) or `paper` (12.8 s).
    #[arg(long, value_enum, default_value_t = GaitTiming::Ordinary)]
    pub timing: GaitTiming,
    /// Required with `--set test`: says the run is made to report, after every choice was made.
    #[arg(long)]
    pub report_test_set: bool,
    /// Only these walk seeds (development only: the test set is walked whole).
    #[arg(long, value_delimiter = ',')]
    pub seeds: Vec<u64>,
    /// Only these course names (development only).
    #[arg(long, value_delimiter = ',')]
    pub courses: Vec<String>,
    /// Walk at most this many simulated seconds of each course (development only; for quick looks).
    #[arg(long)]
    pub max_duration: Option<f64>,
    /// Decision threshold instead of the model's (development only).
    #[arg(long)]
    pub decider_threshold: Option<f64>,
    /// Evidence cap per slot instead of the model's (development only).
    #[arg(long)]
    pub decider_cap: Option<f64>,
    /// Slots the disturbance gate stays shut after a disturbed one, instead of the model's
    /// (development only).
    #[arg(long)]
    pub decider_disturbance_hold: Option<u32>,
    /// Dwell in seconds instead of the model's (development only).
    #[arg(long)]
    pub decider_dwell_seconds: Option<f64>,
    /// Disturbance gate in rad/s instead of the model's, 0 for none (development only).
    #[arg(long)]
    pub decider_disturbance_rate: Option<f64>,
    /// Walk with the robot core's balance stabiliser on (`BalanceConfig::default()`; it is off as shipped,
    /// docs/experiments/walk-balance.md) (development only).
    #[arg(long)]
    pub balance: bool,
    /// Recognise the raw IMU readings: skip each robot's calibration on a level floor (development
    /// only; for comparing with the pipeline before the calibration existed).
    #[arg(long)]
    pub raw_imu: bool,
    /// Runs walked at once.
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Print one JSON object at the end instead of the table.
    #[arg(long)]
    pub json: bool,
    /// The gait database and terrain model (default: the user's overrides, else the embedded ones).
    #[command(flatten)]
    pub calibration: CalibrationArgs,
}

/// The pre-registration file (`kind` `terrain_evaluation`), as far as this command reads it.
#[derive(Debug, Clone, Deserialize)]
pub struct EvaluationFile {
    /// Must be `terrain_evaluation`.
    pub kind: String,
    /// The development set.
    pub development: EvaluationSet,
    /// The test set.
    pub test: EvaluationSet,
}

/// One set: its seeds and its courses per timing.
#[derive(Debug, Clone, Deserialize)]
pub struct EvaluationSet {
    /// Simulator seeds of the walks.
    pub walk_seeds: Vec<u64>,
    /// Courses per timing.
    pub courses: CoursesByTiming,
}

/// Courses per timing.
#[derive(Debug, Clone, Deserialize)]
pub struct CoursesByTiming {
    /// At the 0.8 s walk.
    pub ordinary: Vec<EvaluationCourse>,
    /// At the paper's 12.8 s walk.
    pub paper: Vec<EvaluationCourse>,
}

/// One course to walk.
#[derive(Debug, Clone, Deserialize, Serialize)]
pub struct EvaluationCourse {
    /// Its name in reports.
    pub name: String,
    /// The simulator's course string.
    pub course: String,
    /// Simulated seconds to walk it.
    pub duration_s: f64,
}

/// One walked run, scored.
#[derive(Debug, Clone, Serialize)]
pub struct RunResult {
    /// The course's name.
    pub course: String,
    /// The walk seed.
    pub seed: u64,
    /// Simulated seconds walked.
    pub duration_s: f64,
    /// Metres walked (truth).
    pub distance_m: f64,
    /// When the robot fell, s.
    pub fall_time_s: Option<f64>,
    /// The TDSM model's scores.
    pub tdsm: NetworkScore,
    /// The conventional network's, on the same frames.
    pub conventional: Option<NetworkScore>,
}

/// One network's scores on one run.
#[derive(Debug, Clone, Serialize)]
pub struct NetworkScore {
    /// Slots scored.
    pub slots: u64,
    /// Fraction of slots whose own estimate was right.
    pub rate: f64,
    /// Decision switches.
    pub switches: u64,
    /// Switches to a terrain the stance foot was not on.
    pub false_switches: u64,
    /// Terrain changes never followed.
    pub missed: u64,
    /// Every followed change's delay.
    pub delays: Vec<DetectionDelay>,
}

impl NetworkScore {
    fn of(slots: &[TimedSlot]) -> NetworkScore {
        let phases: Vec<OnlinePhase> = slots.iter().map(|slot| slot.phase).collect();
        let score = OnlineScore::of(&phases);
        NetworkScore {
            slots: score.phases,
            rate: score.estimate_rate(),
            switches: score.switches,
            false_switches: score.false_switches,
            missed: score.missed,
            delays: detection_delays(slots),
        }
    }
}

/// The conventional network classifying the station's frames beside it, without steering anything.
struct Shadow {
    recognizer: Option<TerrainRecognizer>,
    /// The robot's IMU calibration, taken out as the station takes it out.
    imu: Option<control::imu_calibration::ImuCalibration>,
    /// (frame robot time, estimate, decision) per classified slot.
    classified: Vec<(u64, control::tdsm::Terrain, control::tdsm::Terrain)>,
}

impl Corrector for Shadow {
    fn correction(&mut self, frame: &SensorFrame) -> Option<protocol::HipCorrection> {
        let corrected = self.imu.map_or(*frame, |imu| imu.correct_frame(frame));
        if let Some(recognizer) = self.recognizer.as_mut()
            && let Some(RecognitionEvent::Classified { result, decision, .. }) =
                recognizer.observe(&corrected)
        {
            self.classified
                .push((frame.robot_time_ns, result.terrain, decision));
        }
        None
    }
}

/// Run `station tdsm online`.
pub fn run(args: &OnlineArgs) -> CommandResult {
    if args.set == SetName::Test {
        if !args.report_test_set {
            return Err(
                "--set test walks the pre-registered test set, which is run only to report after every \
                 choice was made on the development set; add --report-test-set to run it"
                    .into(),
            );
        }
        let tuning = [
            (!args.seeds.is_empty(), "--seeds"),
            (!args.courses.is_empty(), "--courses"),
            (args.max_duration.is_some(), "--max-duration"),
            (args.decider_threshold.is_some(), "--decider-threshold"),
            (args.decider_dwell_seconds.is_some(), "--decider-dwell-seconds"),
            (args.decider_cap.is_some(), "--decider-cap"),
            (
                args.decider_disturbance_hold.is_some(),
                "--decider-disturbance-hold",
            ),
            (
                args.decider_disturbance_rate.is_some(),
                "--decider-disturbance-rate",
            ),
            (args.balance, "--balance"),
            (args.raw_imu, "--raw-imu"),
        ];
        if let Some((_, option)) = tuning.iter().find(|(given, _)| *given) {
            return Err(format!(
                "{option} is for development runs; the test set is walked whole, as shipped"
            )
            .into());
        }
    }
    let file = read_evaluation(&args.evaluation)?;
    let set = match args.set {
        SetName::Development => &file.development,
        SetName::Test => &file.test,
    };
    let courses: Vec<EvaluationCourse> = match args.timing {
        GaitTiming::Ordinary => set.courses.ordinary.clone(),
        GaitTiming::Paper => set.courses.paper.clone(),
    }
    .into_iter()
    .filter(|course| args.courses.is_empty() || args.courses.contains(&course.name))
    .collect();
    let seeds: Vec<u64> = set
        .walk_seeds
        .iter()
        .copied()
        .filter(|seed| args.seeds.is_empty() || args.seeds.contains(seed))
        .collect();
    if let Some(unknown) = args.seeds.iter().find(|seed| !set.walk_seeds.contains(seed)) {
        return Err(format!(
            "--seeds {unknown}: not a walk seed of the {} set",
            args.set.label()
        )
        .into());
    }
    if courses.is_empty() || seeds.is_empty() {
        return Err(format!("{}: no course or no seed left to walk", args.evaluation.display()).into());
    }
    let calibration = Calibration::load(&args.calibration)?;
    let mut station = calibration.station_config_at(&WalkChoice::Gait, args.timing)?;
    let Some(terrain) = station.terrain.as_mut() else {
        return Err(station
            .terrain_unavailable
            .unwrap_or_else(|| "terrain recognition is off".into())
            .into());
    };
    let decider = &mut terrain.decider;
    decider.evidence_threshold = args.decider_threshold.unwrap_or(decider.evidence_threshold);
    decider.evidence_cap = args.decider_cap.unwrap_or(decider.evidence_cap);
    decider.disturbance_hold_phases = args
        .decider_disturbance_hold
        .unwrap_or(decider.disturbance_hold_phases);
    if let Some(seconds) = args.decider_dwell_seconds {
        decider.dwell_seconds = Some(seconds);
    }
    if let Some(limit) = args.decider_disturbance_rate {
        decider.disturbance_rate_limit = (limit != 0.0).then_some(limit);
    }
    decider
        .validate()
        .map_err(|error| format!("--decider-*: {error}"))?;
    let conventional = conventional_setup(&calibration, args.timing)?;
    let decider = *decider;
    let runs: Vec<(EvaluationCourse, u64)> = courses
        .iter()
        .flat_map(|course| seeds.iter().map(move |seed| (course.clone(), *seed)))
        .collect();
    eprintln!(
        "station tdsm online: {} set, {} timing, {} runs ({} courses × {} seeds)",
        args.set.label(),
        args.timing,
        runs.len(),
        courses.len(),
        seeds.len()
    );
    let threads = args.threads.clamp(1, runs.len());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results = std::sync::Mutex::new(Vec::new());
    let failure = std::sync::Mutex::new(None);
    // One tick per finished run (a run walks up to --max-duration simulated seconds); hidden unless
    // stderr is a terminal.
    let progress = crate::progress::Progress::new(runs.len() as u64, "tdsm online");
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| {
                loop {
                    let index = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some((course, seed)) = runs.get(index) else {
                        break;
                    };
                    let walked = walk_one(
                        course,
                        *seed,
                        &station,
                        conventional.as_ref().map(|model| (model, decider)),
                        args.max_duration,
                        args.balance,
                        !args.raw_imu,
                    );
                    match walked {
                        Ok(result) => {
                            if !args.json {
                                progress.println(run_line(args.set, &result));
                            }
                            progress.tick(format!("{} seed {seed}", course.name));
                            if let Ok(mut results) = results.lock() {
                                results.push((index, result));
                            }
                        }
                        Err(error) => {
                            if let Ok(mut failure) = failure.lock() {
                                failure.get_or_insert(format!("{} seed {seed}: {error}", course.name));
                            }
                        }
                    }
                }
            });
        }
    });
    progress.finish();
    if let Some(error) = failure.into_inner().ok().flatten() {
        return Err(error.into());
    }
    let mut results = results.into_inner().map_err(|_| "a run thread panicked")?;
    results.sort_by_key(|(index, _)| *index);
    let results: Vec<RunResult> = results.into_iter().map(|(_, result)| result).collect();
    let overall = Overall::of(&results);
    if args.json {
        let object = serde_json::json!({
            "set": args.set,
            "timing": args.timing.to_string(),
            "evaluation": args.evaluation.display().to_string(),
            "runs": results,
            "overall": overall,
        });
        println!("{}", serde_json::to_string(&object)?);
    } else {
        for line in overall.lines(args.set) {
            println!("{line}");
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn read_evaluation(path: &Path) -> Result<EvaluationFile, Box<dyn std::error::Error + Send + Sync>> {
    let text = std::fs::read_to_string(path).map_err(|error| format!("{}: {error}", path.display()))?;
    let file: EvaluationFile =
        serde_json::from_str(&text).map_err(|error| format!("{}: {error}", path.display()))?;
    if file.kind != "terrain_evaluation" {
        return Err(format!(
            "{}: field `kind` is {:?}, expected \"terrain_evaluation\"",
            path.display(),
            file.kind
        )
        .into());
    }
    for course in file
        .development
        .courses
        .ordinary
        .iter()
        .chain(&file.development.courses.paper)
        .chain(&file.test.courses.ordinary)
        .chain(&file.test.courses.paper)
    {
        sim::Course::parse(&course.course)
            .map_err(|error| format!("{}: course {:?}: {error}", path.display(), course.name))?;
        if !(course.duration_s.is_finite() && course.duration_s > 0.0) {
            return Err(format!(
                "{}: course {:?} has duration_s {}, expected a positive number",
                path.display(),
                course.name,
                course.duration_s
            )
            .into());
        }
    }
    Ok(file)
}

/// The conventional network of the model file this timing uses, if the file has one.
fn conventional_setup(
    calibration: &Calibration,
    timing: GaitTiming,
) -> Result<Option<control::tdsm::TdsmModel>, Box<dyn std::error::Error + Send + Sync>> {
    let [flat, _, _] = match timing {
        GaitTiming::Ordinary => ["flat", "uphill", "downhill"],
        GaitTiming::Paper => ["flat-paper", "uphill-paper", "downhill-paper"],
    };
    let file = match (
        &calibration.terrain_model_flag,
        calibration.gaits.value.by_name(flat),
    ) {
        (Some(path), _) => session::setup::resolve_terrain_model(Some(path.as_path()))?.value,
        (None, Some(entry)) => match &entry.terrain_model {
            Some(name) => calibration.terrain_model_named(name)?.value,
            None => return Ok(None),
        },
        (None, None) => return Ok(None),
    };
    Ok(file.conventional)
}

fn walk_one(
    course: &EvaluationCourse,
    seed: u64,
    station: &control::station::StationConfig,
    conventional: Option<(&control::tdsm::TdsmModel, DeciderConfig)>,
    max_duration: Option<f64>,
    balance: bool,
    calibrate_imu: bool,
) -> Result<RunResult, Box<dyn std::error::Error + Send + Sync>> {
    let duration = max_duration.map_or(course.duration_s, |most| most.min(course.duration_s));
    let mut config =
        LockstepConfig::with_simulator(sim::Course::parse(&course.course)?, seed, station.clone());
    if balance {
        config.executor.balance = control::walk::BalanceConfig::default();
    }
    // Each robot is calibrated on a level floor before it walks, as a real one is in the lab.
    if calibrate_imu {
        config = config.with_imu_calibrated()?;
    }
    let imu = config.station.imu_calibration;
    let mut shadow = Shadow {
        recognizer: conventional
            .map(|(model, decider)| TerrainRecognizer::new(model.clone(), decider))
            .transpose()?,
        imu,
        classified: Vec::new(),
    };
    let summary = run_walk(
        config,
        &WalkPlan::standing_first(Duration::from_secs_f64(duration)),
        None,
        &mut shadow,
    )?;
    let tdsm_slots = timed(&summary.timeline);
    let conventional = shadow
        .recognizer
        .is_some()
        .then(|| NetworkScore::of(&shadow_slots(&summary, &shadow.classified)));
    Ok(RunResult {
        course: course.name.clone(),
        seed,
        duration_s: summary.duration_s,
        distance_m: summary.distance_m,
        fall_time_s: summary.fall_time_s,
        tdsm: NetworkScore::of(&tdsm_slots),
        conventional,
    })
}

fn timed(timeline: &[SlotRecord]) -> Vec<TimedSlot> {
    timeline
        .iter()
        .map(|record| TimedSlot {
            phase: OnlinePhase {
                actual: record.actual,
                estimate: record.estimate,
                decision: record.decision,
            },
            time_s: record.time_s,
            distance_m: record.distance_m,
            odometry_m: record.odometry_m,
        })
        .collect()
}

/// The shadow's slots scored against the truth of the station's slot classified on the same frame.
fn shadow_slots(
    summary: &WalkSummary,
    classified: &[(u64, control::tdsm::Terrain, control::tdsm::Terrain)],
) -> Vec<TimedSlot> {
    let mut slots: Vec<TimedSlot> = Vec::with_capacity(classified.len());
    let mut records = summary.timeline.iter().peekable();
    for &(time_ns, estimate, decision) in classified {
        // Both classify a slot on the first frame of the next one, so the station's record of the same
        // slot carries the same frame time; slots only one of them classified are left out.
        while records
            .peek()
            .is_some_and(|record| record.frame_time_ns < time_ns)
        {
            records.next();
        }
        let Some(record) = records.peek().filter(|record| record.frame_time_ns == time_ns) else {
            continue;
        };
        slots.push(TimedSlot {
            phase: OnlinePhase {
                actual: record.actual,
                estimate,
                decision,
            },
            time_s: record.time_s,
            distance_m: record.distance_m,
            odometry_m: record.odometry_m,
        });
    }
    let mut phases: Vec<OnlinePhase> = slots.iter().map(|slot| slot.phase).collect();
    debounce_truth(&mut phases, TRUTH_MINIMUM_RUN);
    for (slot, phase) in slots.iter_mut().zip(phases) {
        slot.phase = phase;
    }
    slots
}

fn delays_text(delays: &[DetectionDelay]) -> String {
    if delays.is_empty() {
        return "none".into();
    }
    delays
        .iter()
        .map(|delay| {
            format!(
                "{} slots/{:.2} s/{:.3} m",
                delay.slots, delay.seconds, delay.metres
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn run_line(set: SetName, result: &RunResult) -> String {
    let tdsm = &result.tdsm;
    let mut line = format!(
        "[{}] {} seed {}: {:.1} s, {:.2} m{}; TDSM {} slots {:.2} % right, {} switches ({} false), {} missed, delays {}",
        set.label(),
        result.course,
        result.seed,
        result.duration_s,
        result.distance_m,
        result
            .fall_time_s
            .map_or(String::new(), |time| format!(", FELL at {time:.1} s")),
        tdsm.slots,
        100.0 * tdsm.rate,
        tdsm.switches,
        tdsm.false_switches,
        tdsm.missed,
        delays_text(&tdsm.delays)
    );
    if let Some(conventional) = &result.conventional {
        line.push_str(&format!(
            "; conventional {:.2} % right, {} switches ({} false)",
            100.0 * conventional.rate,
            conventional.switches,
            conventional.false_switches
        ));
    }
    line
}

/// Pooled figures over every run of the set.
#[derive(Debug, Clone, Serialize)]
pub struct Overall {
    /// Runs walked.
    pub runs: usize,
    /// Runs that fell.
    pub falls: usize,
    /// TDSM, pooled.
    pub tdsm: PooledScore,
    /// The conventional network, pooled.
    pub conventional: Option<PooledScore>,
}

/// One network's pooled figures.
#[derive(Debug, Clone, Serialize)]
pub struct PooledScore {
    /// Slots scored.
    pub slots: u64,
    /// Fraction right over all slots.
    pub rate: f64,
    /// The lowest run's rate.
    pub lowest_run_rate: f64,
    /// Runs whose rate is at least 98 %.
    pub runs_at_98: usize,
    /// Median detection delay, s.
    pub median_delay_s: Option<f64>,
    /// 90th percentile detection delay, s.
    pub p90_delay_s: Option<f64>,
    /// Median detection delay, m walked.
    pub median_delay_m: Option<f64>,
    /// Median detection delay, slots.
    pub median_delay_slots: Option<f64>,
    /// Changes followed.
    pub changes_followed: usize,
    /// Changes missed.
    pub missed: u64,
    /// False switches, all runs.
    pub false_switches: u64,
    /// False switches in runs that did not fall.
    pub false_switches_without_falls: u64,
}

impl PooledScore {
    fn of<'a>(scores: impl Iterator<Item = (&'a NetworkScore, bool)> + Clone) -> PooledScore {
        let slots: u64 = scores.clone().map(|(score, _)| score.slots).sum();
        let right: f64 = scores
            .clone()
            .map(|(score, _)| score.rate * score.slots as f64)
            .sum();
        let delays: Vec<DetectionDelay> = scores
            .clone()
            .flat_map(|(score, _)| score.delays.clone())
            .collect();
        let of = |f: fn(&DetectionDelay) -> f64| delays.iter().map(f).collect::<Vec<f64>>();
        PooledScore {
            slots,
            rate: if slots == 0 { 0.0 } else { right / slots as f64 },
            lowest_run_rate: scores
                .clone()
                .map(|(score, _)| score.rate)
                .fold(f64::INFINITY, f64::min),
            runs_at_98: scores.clone().filter(|(score, _)| score.rate >= 0.98).count(),
            median_delay_s: quantile(&of(|delay| delay.seconds), 0.5),
            p90_delay_s: quantile(&of(|delay| delay.seconds), 0.9),
            median_delay_m: quantile(&of(|delay| delay.metres), 0.5),
            median_delay_slots: quantile(&of(|delay| delay.slots as f64), 0.5),
            changes_followed: delays.len(),
            missed: scores.clone().map(|(score, _)| score.missed).sum(),
            false_switches: scores.clone().map(|(score, _)| score.false_switches).sum(),
            false_switches_without_falls: scores
                .filter(|(_, fell)| !fell)
                .map(|(score, _)| score.false_switches)
                .sum(),
        }
    }

    fn line(&self, name: &str) -> String {
        let seconds = |value: Option<f64>| value.map_or("-".into(), |value| format!("{value:.2} s"));
        format!(
            "{name}: {:.2} % of {} slots right (lowest run {:.2} %, {} runs ≥ 98 %); delays median {} ({} m, {} slots), 90th percentile {} over {} changes, {} missed; {} false switches ({} in runs that did not fall)",
            100.0 * self.rate,
            self.slots,
            100.0 * self.lowest_run_rate,
            self.runs_at_98,
            seconds(self.median_delay_s),
            self.median_delay_m
                .map_or("-".into(), |value| format!("{value:.3}")),
            self.median_delay_slots
                .map_or("-".into(), |value| format!("{value:.0}")),
            seconds(self.p90_delay_s),
            self.changes_followed,
            self.missed,
            self.false_switches,
            self.false_switches_without_falls
        )
    }
}

impl Overall {
    fn of(results: &[RunResult]) -> Overall {
        let tdsm = PooledScore::of(
            results
                .iter()
                .map(|result| (&result.tdsm, result.fall_time_s.is_some())),
        );
        let conventional = results
            .iter()
            .all(|result| result.conventional.is_some())
            .then(|| {
                PooledScore::of(results.iter().filter_map(|result| {
                    result
                        .conventional
                        .as_ref()
                        .map(|score| (score, result.fall_time_s.is_some()))
                }))
            });
        Overall {
            runs: results.len(),
            falls: results
                .iter()
                .filter(|result| result.fall_time_s.is_some())
                .count(),
            tdsm,
            conventional,
        }
    }

    fn lines(&self, set: SetName) -> Vec<String> {
        let mut lines = vec![format!(
            "[{}] overall: {} runs, {} fell",
            set.label(),
            self.runs,
            self.falls
        )];
        lines.push(format!("[{}] {}", set.label(), self.tdsm.line("TDSM")));
        if let Some(conventional) = &self.conventional {
            lines.push(format!(
                "[{}] {}",
                set.label(),
                conventional.line("conventional (N = 1)")
            ));
        }
        lines
    }
}
