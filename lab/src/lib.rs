//! The research lab around the station: batch tools that run many lockstep sessions and turn them into
//! data sets, models, policies, statistics and plots.
//!
//! - [`collect`]: terrain data sets recorded in the simulator;
//! - [`trial`]: repeated walks until a fall per correction method, with paired sign tests;
//! - [`demonstrate`]: demonstration sessions with the scripted demonstrator on the real pad path;
//! - [`tdsm`]: terrain recognition models, trained and evaluated;
//! - [`policy`]: correction policies learned from demonstrations, and their plots;
//! - [`plot`]: the charts, drawn with an embedded font.
//!
//! Every tool is a [`LabCommand`]; the `station` binary offers them as subcommands, the `lab` binary too.
//! Nothing in the station's operator path (UI, pad, link, live sessions) imports this crate: it builds on
//! the `session` crate below both.

pub mod collect;
pub mod demonstrate;
pub mod plot;
pub mod policy;
pub mod tdsm;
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
        }
    }
}
