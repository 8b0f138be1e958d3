//! `station tdsm`: train and evaluate terrain recognition models from MCAP logs.
//!
//! One log is one data set: sensor frames from `/robot/sensors`, labelled by the simulator's ground truth
//! on `/sim/ground_truth` (joined by frame sequence) or, for logs recorded on a real robot, by `--label`.
//! `train` fits the TDSM model and the conventional (N = 1) network on the same windows, tests both on the
//! held-out split and writes one versioned model file; `eval` prints the confusion matrices in the paper's
//! layout, or one JSON object with `--json`. The algorithms are `control::tdsm`; this file only reads,
//! threads and prints.

mod online;
mod recordings;
mod timeline;

pub use online::{OnlineArgs, SetName};
pub use timeline::write_timeline_png;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Duration;

use calibration::tdsm_model::{self, OfflineMetrics, TdsmModelFile, TrainingData};
use clap::{Args, Subcommand, ValueEnum};
use control::tdsm::{
    Dataset, Evaluation, FeatureSpec, LabelledWindow, Optimizer, Sampling, Signal, Split, TdsmModel, Terrain,
    TrainingConfig, TrainingReport, evaluate, train_phase,
};
use protocol::GaitTag;
use session::setup::GaitTiming;

use crate::CommandResult;
use crate::progress::Progress;

/// Arguments of `station tdsm`.
#[derive(Debug, Args)]
pub struct TdsmArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: TdsmAction,
}

/// A terrain given on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
#[allow(missing_docs)]
pub enum TerrainArgument {
    Uphill,
    Flat,
    Downhill,
}

/// How delayed samples are taken, on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SamplingArgument {
    /// The mean of the frames in each sample period (anti-aliased).
    Mean,
    /// The one frame at each sample instant (the paper's taps).
    Instant,
}

/// The optimiser, on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum OptimizerArgument {
    /// Levenberg–Marquardt.
    Lm,
    /// Adam.
    Adam,
}

/// `station tdsm` actions.
#[derive(Debug, Subcommand)]
pub enum TdsmAction {
    /// Train a model from collected logs.
    Train(TrainArgs),
    /// Evaluate a model on collected logs.
    Eval(EvalArgs),
    /// Walk a pre-registered set of courses and seeds (lab/evaluation/terrain.json) and score recognition
    /// online: per-slot rate, detection delays in slots, seconds and metres, false switches, falls.
    Online(OnlineArgs),
}

/// Arguments of `station tdsm train`.
#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Directories of MCAP logs, comma separated (or the option repeated); their sets are numbered on
    /// in the order given.
    #[arg(long, value_delimiter = ',', required = true)]
    pub logs: Vec<PathBuf>,
    /// Gait timing the logs were walked at: sets the defaults of `--slots`, `--sample-period-ms` and
    /// `--delays` and the gait period stored in the model (docs/tdsm.md, "Slots and timing").
    #[arg(long, value_enum, default_value_t = GaitTiming::Paper)]
    pub timing: GaitTiming,
    /// Number of delayed samples per input (default: 3 at the paper's timing, 4 at the ordinary one).
    #[arg(long)]
    pub delays: Option<usize>,
    /// Classifier slots per gait period (default: 32 at the paper's timing, 16 at the ordinary one).
    #[arg(long)]
    pub slots: Option<u16>,
    /// Time between delayed samples, ms (default: 100 at the paper's timing, 200 at the ordinary one).
    #[arg(long)]
    pub sample_period_ms: Option<u64>,
    /// Output model file.
    #[arg(long)]
    pub out: PathBuf,
    /// Signals, comma separated: `paper` (the paper's 7), `active_gait` (uphill and downhill gait
    /// indicators), `ankles` (measured ankle pitches), or single names such as `angle_y`.
    #[arg(long, default_value = "paper,active_gait")]
    pub signals: String,
    /// How each delayed sample is taken: `mean` of the frames in its 0.1 s, or the `instant` frame.
    #[arg(long, value_enum, default_value_t = SamplingArgument::Mean)]
    pub sampling: SamplingArgument,
    /// Hidden units per network.
    #[arg(long, default_value_t = 10)]
    pub hidden: usize,
    /// Optimiser.
    #[arg(long, value_enum, default_value_t = OptimizerArgument::Lm)]
    pub optimizer: OptimizerArgument,
    /// Most optimiser steps per phase (default 60 for LM, 2000 for Adam).
    #[arg(long)]
    pub iterations: Option<u32>,
    /// Stop a phase once its training MSE is at or below this.
    #[arg(long, default_value_t = 1e-10)]
    pub target_mse: f64,
    /// L2 penalty on the weights.
    #[arg(long, default_value_t = 1e-2)]
    pub weight_decay: f64,
    /// Seed of the weight initialisation.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Split: `periods:5` (first 5 periods of each log train) or `sets:2` (last 2 logs per terrain test).
    #[arg(long, default_value = "periods:5")]
    pub split: String,
    /// Label every frame with this terrain instead of reading ground truth (real-robot logs).
    #[arg(long, value_enum)]
    pub label: Option<TerrainArgument>,
    /// Store this decision threshold with the model (the station's decider then uses it instead of the
    /// default); for a model whose phases are more or less confident than the default was tuned for.
    #[arg(long)]
    pub decider_threshold: Option<f64>,
    /// Store this dwell after a switch, in seconds of walking, with the model (the station turns it into
    /// whole slots of the model's timing).
    #[arg(long)]
    pub decider_dwell_seconds: Option<f64>,
    /// Store this disturbance gate (peak horizontal angular rate, rad/s; 0 for none) with the model: the
    /// walk's own calm rates depend on its timing (about 0.2 rad/s at the paper's 12.8 s period, 1 rad/s at
    /// the 0.8 s walk), so the gate has to be chosen per model.
    #[arg(long)]
    pub decider_disturbance_rate: Option<f64>,
}

/// Arguments of `station tdsm eval`.
#[derive(Debug, Args)]
pub struct EvalArgs {
    /// Model file (default: the user's `tdsm_model.json` override, else the embedded shipped model).
    #[arg(long = "tdsm-model", visible_alias = "model", value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Directories of MCAP logs, comma separated (or the option repeated); their sets are numbered on
    /// in the order given.
    #[arg(long, value_delimiter = ',', required = true)]
    pub logs: Vec<PathBuf>,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// Windows to test: `model` (the test part of the model's own split), `all`, `periods:N` or `sets:N`.
    #[arg(long, default_value = "model")]
    pub split: String,
    /// Label every frame with this terrain instead of reading ground truth.
    #[arg(long, value_enum)]
    pub label: Option<TerrainArgument>,
    /// Write the PNG of recognition rate per phase (the paper's Fig. 10) to this file; nothing is drawn
    /// without it.
    #[arg(long, value_name = "PNG")]
    pub png: Option<PathBuf>,
    /// Overwrite the `--png` file if it exists (refused otherwise, before the evaluation).
    #[arg(long)]
    pub force: bool,
}

/// Run `station tdsm`.
pub fn run(args: TdsmArgs) -> CommandResult {
    match args.action {
        TdsmAction::Train(train) => {
            let optimizer = match train.optimizer {
                OptimizerArgument::Lm => Optimizer::LevenbergMarquardt {
                    initial_damping: 1e-2,
                },
                OptimizerArgument::Adam => Optimizer::Adam { learning_rate: 1e-2 },
            };
            let default_iterations = match optimizer {
                Optimizer::LevenbergMarquardt { .. } => TrainingConfig::default().max_iterations,
                Optimizer::Adam { .. } => 2000,
            };
            let config = TrainingConfig {
                hidden_count: train.hidden,
                optimizer,
                target_mse: train.target_mse,
                max_iterations: train.iterations.unwrap_or(default_iterations),
                seed: train.seed,
                weight_decay: train.weight_decay,
            };
            let timing = TimingSpec::of(train.timing);
            let spec = FeatureSpec {
                signals: parse_signals(&train.signals)?,
                delays: train.delays.unwrap_or(timing.delays),
                sample_period: Duration::from_millis(
                    train.sample_period_ms.unwrap_or(timing.sample_period_ms),
                ),
                slot_count: train.slots.unwrap_or(timing.slots),
                gait_period: Some(timing.gait_period),
                sampling: match train.sampling {
                    SamplingArgument::Mean => Sampling::BinMean,
                    SamplingArgument::Instant => Sampling::Instant,
                },
            };
            spec.validate()
                .map_err(|error| format!("--delays/--slots/--sample-period-ms: {error}"))?;
            let split = parse_split(&train.split)?.ok_or("--split all is only for eval")?;
            // Checked before hours of data are read and trained on.
            let decider = if train.decider_threshold.is_some()
                || train.decider_dwell_seconds.is_some()
                || train.decider_disturbance_rate.is_some()
            {
                let default = control::terrain::DeciderConfig::default();
                let decider = control::terrain::DeciderConfig {
                    evidence_threshold: train.decider_threshold.unwrap_or(default.evidence_threshold),
                    dwell_seconds: train.decider_dwell_seconds,
                    disturbance_rate_limit: match train.decider_disturbance_rate {
                        // 0 turns the gate off, as `--decider-disturbance-rate 0` does online.
                        Some(limit) => (limit != 0.0).then_some(limit),
                        None => default.disturbance_rate_limit,
                    },
                    ..default
                };
                decider.validate().map_err(|error| {
                    format!("--decider-threshold/--decider-dwell-seconds/--decider-disturbance-rate: {error}")
                })?;
                Some(decider)
            } else {
                None
            };
            let out = ModelOutput {
                path: &train.out,
                decider,
            };
            train_command(&train.logs, spec, &config, split, train.label, &out)
        }
        TdsmAction::Eval(eval) => eval_command(&eval),
        TdsmAction::Online(online) => online::run(&online),
    }
}

/// The feature defaults of a gait timing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimingSpec {
    /// Classifier slots per period.
    pub slots: u16,
    /// Time between samples, ms.
    pub sample_period_ms: u64,
    /// Delayed samples.
    pub delays: usize,
    /// The gaits' period.
    pub gait_period: Duration,
}

impl TimingSpec {
    /// The paper's 32 slots of 0.4 s with three 0.1 s samples; the ordinary walk's 16 slots of 50 ms with
    /// four bin-mean samples 200 ms apart (0.8 s of signal, one whole period: a slope is a steady offset
    /// that a longer window averages out of the step's own motion), chosen on development data
    /// (docs/experiments/tdsm-ordinary-timing.md, "A whole period in the window").
    pub fn of(timing: GaitTiming) -> TimingSpec {
        match timing {
            GaitTiming::Paper => TimingSpec {
                slots: 32,
                sample_period_ms: 100,
                delays: 3,
                gait_period: control::tdsm::PAPER_GAIT_PERIOD,
            },
            GaitTiming::Ordinary => TimingSpec {
                slots: 16,
                sample_period_ms: 200,
                delays: 4,
                gait_period: Duration::from_millis(800),
            },
        }
    }
}

/// Where a trained model goes, and the decider settings stored with it.
struct ModelOutput<'a> {
    path: &'a Path,
    decider: Option<control::terrain::DeciderConfig>,
}

fn train_command(
    logs: &[PathBuf],
    spec: FeatureSpec,
    config: &TrainingConfig,
    split: Split,
    label: Option<TerrainArgument>,
    output: &ModelOutput<'_>,
) -> CommandResult {
    let out = output.path;
    let (dataset, sources) = load_directories(logs, &spec, label, false)?;
    let (train_set, test_set) = dataset.split(split);
    if train_set.windows.is_empty() || test_set.windows.is_empty() {
        return Err(format!(
            "{}: the split leaves {} training and {} test windows; both must be non-empty",
            display_directories(logs),
            train_set.windows.len(),
            test_set.windows.len()
        )
        .into());
    }
    // One bar over both networks' phases: the TDSM model's, then the conventional network's.
    let progress = Progress::new(2 * u64::from(train_set.spec.slot_count), "tdsm train: training");
    let started = std::time::Instant::now();
    let (model, training) = train_parallel(&train_set, config, &progress, "TDSM")?;
    let tdsm_seconds = started.elapsed().as_secs_f64();
    let conventional_train = train_set
        .with_delays(1)
        .ok_or("no conventional view of the windows")?;
    let (conventional, conventional_training) =
        train_parallel(&conventional_train, config, &progress, "conventional")?;
    progress.finish();
    let tdsm_result = evaluate(&model, &test_set)?;
    let conventional_test = test_set
        .with_delays(1)
        .ok_or("no conventional view of the windows")?;
    let conventional_result = evaluate(&conventional, &conventional_test)?;
    let file = TdsmModelFile {
        model,
        conventional: Some(conventional),
        training_data: TrainingData {
            hash: tdsm_model::hash_dataset(&train_set),
            windows: train_set.windows.len() as u64,
            sources,
            split,
        },
        training,
        conventional_training: Some(conventional_training),
        offline: Some(OfflineMetrics {
            tdsm: tdsm_result.clone(),
            conventional: Some(conventional_result.clone()),
        }),
        decider: output.decider,
    };
    tdsm_model::save(out, &file)?;
    println!(
        "trained {} slots on {} windows in {tdsm_seconds:.1} s (worst training MSE {:.2e}); wrote {}",
        file.model.phases.len(),
        train_set.windows.len(),
        file.training.worst_mse(),
        out.display()
    );
    println!(
        "held-out accuracy: TDSM (N = {}) {:.2} %, conventional (N = 1) {:.2} %",
        file.model.spec.delays,
        100.0 * tdsm_result.accuracy,
        100.0 * conventional_result.accuracy
    );
    Ok(ExitCode::SUCCESS)
}

fn eval_command(arguments: &EvalArgs) -> CommandResult {
    if let Some(png) = &arguments.png {
        crate::output::check_new_output(png, "--png", arguments.force)?;
    }
    let (model_path, logs, json, split, label) = (
        arguments.model.as_deref(),
        arguments.logs.as_slice(),
        arguments.json,
        arguments.split.as_str(),
        arguments.label,
    );
    let file = session::setup::resolve_terrain_model(model_path)?.value;
    let (dataset, _) = load_directories(logs, &file.model.spec, label, json)?;
    let skipped = dataset.skipped;
    let test_set = match split {
        "model" => dataset.split(file.training_data.split).1,
        other => match parse_split(other)? {
            None => dataset,
            Some(split) => dataset.split(split).1,
        },
    };
    if test_set.windows.is_empty() {
        return Err(format!(
            "{}: no test windows under split {split:?}",
            display_directories(logs)
        )
        .into());
    }
    let tdsm_result = evaluate(&file.model, &test_set)?;
    let conventional_result = match &file.conventional {
        Some(conventional) => {
            let view = test_set
                .with_delays(conventional.spec.delays)
                .ok_or("the conventional network reads more delays than the TDSM model")?;
            Some(evaluate(conventional, &view)?)
        }
        None => None,
    };
    if json {
        let mut object = evaluation_json(&tdsm_result);
        object["delays"] = file.model.spec.delays.into();
        object["skipped"] = serde_json::to_value(skipped)?;
        if let Some(conventional) = &conventional_result {
            object["conventional"] = evaluation_json(conventional);
        }
        println!("{}", serde_json::to_string(&object)?);
    } else {
        print_table(&format!("TDSM (N = {})", file.model.spec.delays), &tdsm_result);
        if let Some(conventional) = &conventional_result {
            print_table("Conventional ANN (N = 1)", conventional);
        }
    }
    if let Some(png) = &arguments.png {
        write_per_phase_png(
            png,
            file.model.spec.delays,
            &tdsm_result,
            conventional_result.as_ref(),
        )?;
        eprintln!("wrote {}", png.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// Every directory's logs as one dataset: the sets of a later directory are numbered after the earlier
/// ones', and a source is named `directory/file` once there is more than one directory. A progress bar
/// counts the logs read (on stderr when it is a terminal, never with `--json`: `json_output`).
fn load_directories(
    directories: &[PathBuf],
    spec: &FeatureSpec,
    label: Option<TerrainArgument>,
    json_output: bool,
) -> Result<(Dataset, Vec<String>), Box<dyn std::error::Error + Send + Sync>> {
    let mut total = 0_u64;
    for directory in directories {
        total += recordings::list_logs(directory)?.len() as u64;
    }
    let progress = Progress::unless(json_output, total, "tdsm: reading logs");
    let mut merged = Dataset::new(spec.clone())?;
    let mut sources = Vec::new();
    for directory in directories {
        let (dataset, names) = recordings::load_dataset(directory, spec, label, &progress)?;
        let offset = u32::try_from(sources.len()).map_err(|_| "too many logs")?;
        merged
            .windows
            .extend(dataset.windows.into_iter().map(|mut window| {
                window.data_set += offset;
                window
            }));
        merged.skipped.not_finite += dataset.skipped.not_finite;
        merged.skipped.incomplete += dataset.skipped.incomplete;
        merged.skipped.period_mismatch += dataset.skipped.period_mismatch;
        if directories.len() == 1 {
            sources.extend(names);
        } else {
            let prefix = directory.file_name().map_or_else(
                || directory.display().to_string(),
                |name| name.to_string_lossy().into_owned(),
            );
            sources.extend(names.into_iter().map(|name| format!("{prefix}/{name}")));
        }
    }
    Ok((merged, sources))
}

fn display_directories(directories: &[PathBuf]) -> String {
    directories
        .iter()
        .map(|directory| directory.display().to_string())
        .collect::<Vec<_>>()
        .join(",")
}

/// Fig. 10: recognition rate per phase, TDSM beside the conventional network.
fn write_per_phase_png(
    path: &Path,
    delays: usize,
    tdsm: &Evaluation,
    conventional: Option<&Evaluation>,
) -> Result<(), crate::plot::PlotError> {
    use crate::plot::{CategorySeries, ChartLabels};
    // Phases are discrete: one bar per phase and method, numbered from 1 as the text tables are, on the
    // whole 0–100 % scale (a rate axis from 90 % makes a small difference look large).
    let phases = tdsm
        .per_phase
        .iter()
        .chain(
            conventional
                .iter()
                .flat_map(|evaluation| evaluation.per_phase.iter()),
        )
        .map(|phase| usize::from(phase.phase) + 1)
        .max()
        .unwrap_or(0);
    let series_of = |label: String, evaluation: &Evaluation| {
        let mut values = vec![None; phases];
        for phase in &evaluation.per_phase {
            if let Some(slot) = values.get_mut(usize::from(phase.phase)) {
                *slot = Some(100.0 * phase.rate);
            }
        }
        CategorySeries { label, values }
    };
    let mut series = vec![series_of(format!("TDSM (N = {delays})"), tdsm)];
    if let Some(conventional) = conventional {
        series.push(series_of("conventional (N = 1)".into(), conventional));
    }
    let samples = tdsm.samples;
    let labels = ChartLabels {
        title: format!("Recognition rate per gait phase ({samples} test windows)"),
        x_axis: "phase (from 1)".into(),
        y_axis: "recognition rate (%)".into(),
    };
    let categories: Vec<String> = (1..=phases).map(|phase| phase.to_string()).collect();
    crate::plot::category_bars(path, &labels, &categories, &series, 0.0..100.0)
}

fn evaluation_json(evaluation: &Evaluation) -> serde_json::Value {
    serde_json::json!({
        "accuracy": evaluation.accuracy,
        "per_class": evaluation.per_class,
        "confusion": evaluation.confusion.counts,
        "per_phase": evaluation.per_phase,
        "samples": evaluation.samples,
    })
}

fn print_table(title: &str, evaluation: &Evaluation) {
    println!("{title}: {} test windows", evaluation.samples);
    println!(
        "{:<18}{:>10}{:>10}{:>10}{:>10}",
        "actual \\ estimate", "uphill", "flat", "downhill", "rate"
    );
    for actual in Terrain::ALL {
        let row = evaluation.confusion.counts.get(actual);
        // An absent class has no rate; the average is over the classes present, as in the paper.
        let rate = evaluation
            .confusion
            .rate(actual)
            .map_or_else(|| "-".to_string(), |rate| format!("{:.2}%", 100.0 * rate));
        println!(
            "{:<18}{:>10}{:>10}{:>10}{:>10}",
            actual.name(),
            row.uphill,
            row.flat,
            row.downhill,
            rate
        );
    }
    println!("{:<48}{:>9.2}%", "average", 100.0 * evaluation.accuracy);
    let phases: Vec<String> = evaluation
        .per_phase
        .iter()
        .map(|phase| format!("{}:{:.0}", phase.phase + 1, 100.0 * phase.rate))
        .collect();
    println!("per phase (%): {}\n", phases.join(" "));
}

/// Train every phase, spreading the phases over the machine's cores; the result does not depend on the
/// number of threads because each phase is seeded on its own.
fn train_parallel(
    dataset: &Dataset,
    config: &TrainingConfig,
    progress: &Progress,
    network: &str,
) -> Result<(TdsmModel, TrainingReport), Box<dyn std::error::Error + Send + Sync>> {
    let phase_count = dataset.spec.slot_count;
    let inputs = dataset.spec.input_count();
    let threads = std::thread::available_parallelism()
        .map_or(1, usize::from)
        .min(usize::from(phase_count));
    let per_phase: Vec<Vec<&LabelledWindow>> = (0..phase_count)
        .map(|phase| {
            dataset
                .windows
                .iter()
                .filter(|window| window.slot == phase)
                .collect()
        })
        .collect();
    let results = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..threads)
            .map(|thread| {
                let per_phase = &per_phase;
                scope.spawn(move || {
                    (0..phase_count)
                        .filter(|phase| usize::from(*phase) % threads == thread)
                        .map(|phase| {
                            let result = train_phase(phase, inputs, &per_phase[usize::from(phase)], config);
                            // Phases count from 1 for a person, as the tables and plots do.
                            progress.tick(format!("{network} phase {} trained", phase + 1));
                            (phase, result)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        let mut all = Vec::new();
        for handle in handles {
            all.extend(handle.join().map_err(|_| "a training thread panicked")?);
        }
        Ok::<_, &str>(all)
    })?;
    let mut results = results;
    results.sort_by_key(|(phase, _)| *phase);
    let mut phases = Vec::new();
    let mut reports = Vec::new();
    for (_, result) in results {
        let (classifier, report) = result?;
        phases.push(classifier);
        reports.push(report);
    }
    Ok((
        TdsmModel {
            spec: dataset.spec.clone(),
            phases,
        },
        TrainingReport {
            config: *config,
            phases: reports,
        },
    ))
}

/// `periods:N`, `sets:N`, or `all` (→ `None`).
fn parse_split(text: &str) -> Result<Option<Split>, String> {
    let bad = || format!("--split {text:?}: expected `periods:N`, `sets:N` or `all`");
    if text == "all" {
        return Ok(None);
    }
    let (kind, count) = text.split_once(':').ok_or_else(bad)?;
    let count: u64 = count.parse().map_err(|_| bad())?;
    match kind {
        "periods" => Ok(Some(Split::FirstPeriods { train_periods: count })),
        "sets" => Ok(Some(Split::HoldOutSets {
            test_sets: usize::try_from(count).map_err(|_| bad())?,
        })),
        _ => Err(bad()),
    }
}

/// Comma-separated signal names and groups.
fn parse_signals(text: &str) -> Result<Vec<Signal>, String> {
    use control::tdsm::LegJoint;
    use protocol::Side;
    let mut signals = Vec::new();
    for name in text.split(',').map(str::trim).filter(|name| !name.is_empty()) {
        let group: Vec<Signal> = match name {
            "paper" => Signal::PAPER.to_vec(),
            "active_gait" => [GaitTag::Uphill, GaitTag::Downhill].map(Signal::ActiveGait).to_vec(),
            "ankles" => [Side::Left, Side::Right]
                .map(|side| Signal::MeasuredLegJoint { side, joint: LegJoint::AnklePitch })
                .to_vec(),
            "soles" => vec![Signal::SolePitch, Signal::SoleRoll],
            // Single signals go by their serialised names: angle_x, gyroscope_y, accelerometer_z, …
            single => vec![serde_json::from_value(serde_json::Value::String(single.into())).map_err(|_| {
                format!(
                    "--signals: unknown signal {single:?}; known: paper, active_gait, ankles, soles, sole_pitch, sole_roll, angle_x, angle_y, \
                     gyroscope_x, gyroscope_y, gyroscope_z, accelerometer_x, accelerometer_y, accelerometer_z"
                )
            })?],
        };
        for signal in group {
            if !signals.contains(&signal) {
                signals.push(signal);
            }
        }
    }
    if signals.is_empty() {
        return Err("--signals is empty".into());
    }
    Ok(signals)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_and_signals_parse_and_bad_ones_are_named() {
        assert_eq!(
            parse_split("periods:5"),
            Ok(Some(Split::FirstPeriods { train_periods: 5 }))
        );
        assert_eq!(
            parse_split("sets:2"),
            Ok(Some(Split::HoldOutSets { test_sets: 2 }))
        );
        assert_eq!(parse_split("all"), Ok(None));
        assert!(parse_split("weeks:2").unwrap_err().contains("weeks:2"));
        assert_eq!(parse_signals("paper").unwrap().len(), 7);
        assert_eq!(parse_signals("paper,active_gait,angle_y").unwrap().len(), 9);
        assert!(
            parse_signals("paper,magnetometer")
                .unwrap_err()
                .contains("magnetometer")
        );
    }
}
