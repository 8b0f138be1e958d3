//! The research lab around the station: batch tools that run many lockstep sessions and turn them into
//! data sets, models, policies, statistics and plots.
//!
//! - [`collect`]: terrain data sets recorded in the simulator;
//! - [`trial`]: repeated walks until a fall per correction method, with paired sign tests;
//! - [`demonstrate`]: demonstration sessions with the scripted demonstrator on the real pad path;
//! - [`tdsm`]: terrain recognition models, trained and evaluated;
//! - [`policy`]: correction policies learned from demonstrations, and their plots;
//! - [`plot`]: the charts, drawn with an embedded font;
//! - [`shard`]: `--shard K/N` and `--results DIR` for sweeps across machines, and `merge`.
//!
//! Every tool is a [`LabCommand`]; the `station` binary offers them as subcommands, the `lab` binary too.
//! Nothing in the station's operator path (UI, pad, link, live sessions) imports this crate: it builds on
//! the `session` crate below both.

pub mod collect;
pub mod demonstrate;
pub use session::output;
pub mod plot;
pub mod policy;
pub mod progress;
pub mod rounds;
pub mod shard;
pub mod tdsm;
pub mod teacher;
pub mod trial;

use std::process::ExitCode;

use clap::Subcommand;

/// What a tool returns: an exit code, or an error whose message names the file, field or value involved.
pub type CommandResult = Result<ExitCode, Box<dyn std::error::Error + Send + Sync>>;

/// The lab's tools, as subcommands.
#[derive(Debug, Subcommand)]
pub enum LabCommand {
    /// Record terrain data sets in the simulator.
    Collect(collect::CollectArgs),
    /// Terrain recognition models: train and evaluate.
    Tdsm(tdsm::TdsmArgs),
    /// Correction policies learned from demonstrations.
    Policy(policy::PolicyArgs),
    /// Record demonstration sessions in lockstep with the scripted demonstrator.
    Demonstrate(demonstrate::DemonstrateArgs),
    /// Repeated walks until a fall, per correction method.
    Trial(trial::TrialArgs),
    /// Combine the `--results` of the shards of one `trial` or `collect` sweep into the report one
    /// process would have printed.
    Merge(MergeArgs),
}

/// Arguments of `merge`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The shards' `--results` directories (one shared directory is enough).
    #[arg(required = true, value_name = "DIR")]
    pub directories: Vec<std::path::PathBuf>,
    /// Print a trial's reports as JSON, one object per method, as `trial --json` does.
    #[arg(long)]
    pub json: bool,
    /// Draw a trial's box plot to this PNG, as `trial --plot` does.
    #[arg(long, value_name = "PNG")]
    pub plot: Option<std::path::PathBuf>,
    /// Overwrite the `--plot` file if it exists (refused otherwise).
    #[arg(long)]
    pub force: bool,
}

/// Merge the shards in `args.directories`, whichever tool wrote them.
fn merge(args: &MergeArgs) -> CommandResult {
    if let Some(path) = &args.plot {
        output::check_new_output(path, "--plot", args.force)?;
    }
    let tools = shard::tools_in(&args.directories)?;
    match tools.iter().map(String::as_str).collect::<Vec<_>>().as_slice() {
        ["trial"] => trial::merge(&args.directories, args.json, args.plot.as_deref()),
        ["collect"] => collect::merge(&args.directories),
        [] => Err("merge: no trial or collect result files in the directories given".into()),
        several => Err(format!(
            "merge: result files of several tools ({}) in the directories given; merge one sweep at a time",
            several.join(", ")
        )
        .into()),
    }
}

impl LabCommand {
    /// Whether the tool records lockstep logs, which a SIGINT or SIGTERM must finish before the process
    /// exits.
    pub fn records_logs(&self) -> bool {
        matches!(
            self,
            LabCommand::Collect(_) | LabCommand::Demonstrate(_) | LabCommand::Trial(_)
        )
    }

    /// Run the tool.
    pub fn run(self) -> CommandResult {
        match self {
            LabCommand::Collect(args) => collect::run(args),
            LabCommand::Tdsm(args) => tdsm::run(args),
            LabCommand::Policy(args) => policy::run(args),
            LabCommand::Demonstrate(args) => demonstrate::run(args),
            LabCommand::Trial(args) => trial::run(args),
            LabCommand::Merge(args) => merge(&args),
        }
    }
}
