//! The station's calibration: each file resolved by `calibration::source` (a flag, the user's
//! calibration directory, the copy built into the binary) and announced on stderr, one line each.
//!
//! A session needs the gait database and the terrain model; `trial` and `demonstrate` add a walk cycle and
//! a policy. Commands load a [`Calibration`] from their own flags. The operator UI and `run --realtime`
//! build their session in `runtime`, which asks [`process_calibration`]: the flags `cli::parse` recorded
//! with [`use_for_process`], or none. Either way a broken override stops the session with the file named;
//! recognition is never switched off because a file is missing, since the embedded model is always there.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use std::sync::{Mutex, OnceLock};

use calibration::gait_database::GaitDatabase;
use calibration::imu::ImuCalibrationFile;
use calibration::policy::{HandTunedPolicy, LearnedPolicyFile};
use calibration::source::{self, Resolved, Shipped};
use calibration::tdsm_model::TdsmModelFile;
use calibration::walk_cycle::WalkCycleFile;
use control::imu_calibration::ImuCalibration;
use control::station::TerrainSetup;
use protocol::CorrectionPolicy;

use super::SetupError;

/// The calibration files a session command takes on its command line.
#[derive(Debug, Clone, Default, PartialEq, Eq, clap::Args)]
pub struct CalibrationArgs {
    /// Gait database file, instead of `gaits.json` in the user's calibration directory or the embedded
    /// default (docs/calibration.md).
    #[arg(long, value_name = "FILE")]
    pub gait_database: Option<PathBuf>,
    /// Terrain recognition (TDSM) model file, instead of `tdsm_model.json` in the user's calibration
    /// directory or the embedded default (docs/calibration.md).
    #[arg(long = "tdsm-model", visible_alias = "model", value_name = "FILE")]
    pub tdsm_model: Option<PathBuf>,
}

/// The user's calibration directory: `calibration/` in the station's configuration directory
/// (`~/.config/nao-station/calibration` on Linux). `None` when the system names no home directory, in
/// which case only flags and the embedded defaults are used.
pub fn user_calibration_directory() -> Option<PathBuf> {
    directories::ProjectDirs::from("", "", "nao-station")
        .map(|directories| directories.config_dir().join(source::USER_SUBDIRECTORY))
}

/// Print `resolved`'s origin on stderr once per process (a trial resolves its walk cycle for every run).
pub fn announce<T>(resolved: &Resolved<T>) {
    static ANNOUNCED: Mutex<BTreeSet<String>> = Mutex::new(BTreeSet::new());
    let line = resolved.description();
    // A poisoned set only means a thread panicked while printing; announcing again is harmless.
    let first = ANNOUNCED
        .lock()
        .map_or(true, |mut announced| announced.insert(line.clone()));
    if first {
        eprintln!("station: {line}");
    }
}

/// Resolve one versioned calibration with the user's directory, and announce it.
fn resolve<T: calibration::file::Versioned>(
    shipped: &Shipped,
    flag: Option<&Path>,
) -> Result<Resolved<T>, SetupError> {
    let resolved = source::resolve::<T>(shipped, flag, user_calibration_directory().as_deref())?;
    announce(&resolved);
    Ok(resolved)
}

/// The gait database: `flag`, else the one given before the subcommand (`station --gait-database F
/// run`), else the user's `gaits.json`, else the embedded one.
pub fn resolve_gait_database(flag: Option<&Path>) -> Result<Resolved<GaitDatabase>, SetupError> {
    let top = PROCESS_ARGS.get().and_then(|top| top.gait_database.as_deref());
    resolve(&source::GAIT_DATABASE, flag.or(top))
}

/// The terrain model: `flag`, else the one given before the subcommand, else the user's
/// `tdsm_model.json`, else the embedded one.
pub fn resolve_terrain_model(flag: Option<&Path>) -> Result<Resolved<TdsmModelFile>, SetupError> {
    let top = PROCESS_ARGS.get().and_then(|top| top.tdsm_model.as_deref());
    resolve(&source::TDSM_MODEL, flag.or(top))
}

/// The walk cycle to play back: `flag`, else the user's `walk_cycle.json`, else the embedded flat one.
pub fn resolve_walk_cycle(flag: Option<&Path>) -> Result<Resolved<WalkCycleFile>, SetupError> {
    resolve(&source::WALK_CYCLE, flag)
}

/// The hand-tuned policy: `flag`, else the user's `policy_hand_tuned.json`, else the embedded one.
pub fn resolve_hand_tuned_policy(flag: Option<&Path>) -> Result<Resolved<CorrectionPolicy>, SetupError> {
    Ok(resolve::<HandTunedPolicy>(&source::HAND_TUNED_POLICY, flag)?.map(|policy| policy.to_policy()))
}

/// The learned policy: `flag` (a policy file of either kind, as `learned:FILE` always took), else the
/// user's `policy_learned.json`, else the embedded one.
pub fn resolve_learned_policy(flag: Option<&Path>) -> Result<Resolved<CorrectionPolicy>, SetupError> {
    if flag.is_none() {
        return Ok(
            resolve::<LearnedPolicyFile>(&source::LEARNED_POLICY, None)?.map(|file| file.learned.policy)
        );
    }
    let resolved = source::resolve_with(
        &source::LEARNED_POLICY,
        flag,
        None,
        calibration::policy::parse_policy,
    )?;
    announce(&resolved);
    Ok(resolved)
}

/// The terrain model the gait database names for a timing (`GaitEntry::terrain_model`, the file name of
/// a shipped model): `flag`, else the one given before the subcommand, else the user's file of that name,
/// else the shipped copy. A name that is not shipped is an error naming it and the shipped ones.
pub fn resolve_terrain_model_named(
    name: &str,
    flag: Option<&Path>,
) -> Result<Resolved<TdsmModelFile>, SetupError> {
    let top = PROCESS_ARGS.get().and_then(|top| top.tdsm_model.as_deref());
    let Some(shipped) = source::tdsm_model_named(name) else {
        let known: Vec<&str> = source::TDSM_MODELS
            .iter()
            .map(|shipped| shipped.file_name)
            .collect();
        return Err(format!(
            "the gait database names terrain model {name:?}; the shipped terrain models are {}",
            known.join(", ")
        )
        .into());
    };
    resolve(&shipped, flag.or(top))
}

/// What every session reads: the gait database, and the terrain model flag if one was given. The terrain
/// model of a timing is resolved when a session at that timing is set up ([`Calibration::terrain_at`]).
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The gait database.
    pub gaits: Resolved<GaitDatabase>,
    /// `--tdsm-model FILE`: used at whatever timing the session walks (its period is still checked).
    pub terrain_model_flag: Option<PathBuf>,
}

impl Calibration {
    /// Resolve the gait database from `args` and announce where it came from.
    pub fn load(args: &CalibrationArgs) -> Result<Calibration, SetupError> {
        Ok(Calibration {
            gaits: resolve_gait_database(args.gait_database.as_deref())?,
            terrain_model_flag: args.tdsm_model.clone(),
        })
    }

    /// The terrain model file for gaits whose database entry names `name` (or the flag's).
    pub fn terrain_model_named(&self, name: &str) -> Result<Resolved<TdsmModelFile>, SetupError> {
        resolve_terrain_model_named(name, self.terrain_model_flag.as_deref())
    }

    /// Terrain recognition with a model file and the decider settings stored with it.
    pub fn terrain_setup(file: &TdsmModelFile) -> TerrainSetup {
        TerrainSetup {
            model: file.model.clone(),
            decider: file.decider.unwrap_or_default(),
        }
    }
}

/// A real robot's IMU calibration: `flag`, else the user's `imu_calibration.json` if there is one, else
/// none (an IMU calibration has no embedded default: it belongs to one robot). Announced on stderr.
pub fn load_imu_calibration(flag: Option<&Path>) -> Result<Option<ImuCalibration>, SetupError> {
    let (path, origin) = match flag {
        Some(path) => (path.to_owned(), "given on the command line"),
        None => match user_calibration_directory()
            .map(|directory| directory.join(calibration::imu::FILE_NAME))
            .filter(|path| path.exists())
        {
            Some(path) => (path, "user config"),
            None => return Ok(None),
        },
    };
    let file: ImuCalibrationFile = calibration::file::load(&path)?;
    eprintln!(
        "station: IMU calibration: {} ({origin}; measured from {})",
        path.display(),
        file.measured_from
    );
    Ok(Some(file.calibration))
}

/// The flags `cli::parse` found for the process's own session (operator UI, `run --realtime`).
static PROCESS_ARGS: OnceLock<CalibrationArgs> = OnceLock::new();
static PROCESS: OnceLock<Calibration> = OnceLock::new();

/// Record the top-level calibration flags for sessions that `runtime` builds. Only the first call counts:
/// the command line is parsed once.
pub fn use_for_process(args: CalibrationArgs) {
    let _ = PROCESS_ARGS.set(args);
}

/// The calibration of sessions built without their own flags, loaded (and announced) on first use.
pub fn process_calibration() -> Result<&'static Calibration, SetupError> {
    if let Some(loaded) = PROCESS.get() {
        return Ok(loaded);
    }
    let args = PROCESS_ARGS.get().cloned().unwrap_or_default();
    let loaded = Calibration::load(&args)?;
    // Two threads may load at once; both loads are equal and the announcements are deduplicated.
    Ok(PROCESS.get_or_init(|| loaded))
}
