//! `station deploy ROBOT…`: build the NAO agent (or take `--binary`), and install it on the robots of the
//! inventory in parallel, each with its own progress line, then a summary. The steps and the roll-back
//! are in [`crate::deploy`]; docs/fleet.md shows a whole session.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::mpsc;
use std::time::{Duration, Instant};

use clap::Args;
use link::{Identity, Role, TrustFile};

use super::CommandResult;
use crate::deploy::{self, DeployContext, Progress, Release, progress};
use crate::fleet::SshOptions;

/// Arguments of `station deploy`.
#[derive(Debug, Args)]
pub struct DeployArgs {
    /// The robots, by their inventory names; none: every robot of the inventory.
    pub robots: Vec<String>,
    /// Deploy this agent binary instead of building it with `./x nao`.
    #[arg(long, value_name = "PATH")]
    pub binary: Option<PathBuf>,
    /// The project's checkout to build in (default: the current directory).
    #[arg(long, value_name = "DIR")]
    pub source: Option<PathBuf>,
    /// The robot inventory (default: `robots.toml` in the config directory).
    #[arg(long, value_name = "FILE")]
    pub inventory: Option<PathBuf>,
    /// The station's configuration directory (its key and `trusted-agents.txt`).
    #[arg(long, value_name = "DIR")]
    pub config_dir: Option<PathBuf>,
    /// An ssh configuration file (`ssh -F`) instead of `~/.ssh/config`.
    #[arg(long, value_name = "FILE")]
    pub ssh_config: Option<PathBuf>,
    /// The systemd unit to install (default: the shipped `agent/deploy/nao-agent.service`).
    #[arg(long, value_name = "FILE")]
    pub unit: Option<PathBuf>,
    /// Pin an agent this station does not trust yet (a robot's first deploy); without it such a robot
    /// fails at the trust step.
    #[arg(long)]
    pub pair: bool,
    /// Seconds the check waits for the restarted agent to answer.
    #[arg(long, value_name = "SECONDS", default_value_t = 20.0, value_parser = super::positive_seconds)]
    pub check_timeout: f64,
    /// Print every command for every robot, run none.
    #[arg(long)]
    pub dry_run: bool,
}

/// Run `station deploy`.
pub fn run(args: DeployArgs) -> CommandResult {
    let super::FleetSelection {
        config_dir,
        inventory_path,
        robots,
    } = super::FleetSelection::resolve(
        args.config_dir.as_deref(),
        args.inventory.as_deref(),
        &args.robots,
    )?;
    if robots.is_empty() {
        return Err(format!("{}: no robots", inventory_path.display()).into());
    }
    let binary = match (&args.binary, args.dry_run) {
        (Some(binary), _) => binary.clone(),
        (None, true) => {
            println!("build: ./x nao (the static NAO build; docs/agent.md), then deploy its binary");
            let source = args.source.clone().unwrap_or_else(|| PathBuf::from("."));
            source.join(deploy::NAO_BINARY)
        }
        (None, false) => {
            let source = args.source.clone().unwrap_or_else(|| PathBuf::from("."));
            eprintln!(
                "station deploy: building the NAO agent with ./x nao in {}",
                source.display()
            );
            deploy::build_nao_agent(&source)?
        }
    };
    let release = match Release::from_binary(&binary) {
        Ok(release) => release,
        Err(_) if args.dry_run && args.binary.is_none() => Release {
            binary: binary.clone(),
            sha256: "SHA256".to_owned(),
            id: "ID".to_owned(),
            version: "agent (not built yet)".to_owned(),
        },
        Err(error) => return Err(error.into()),
    };
    let unit_template = match &args.unit {
        Some(path) => {
            std::fs::read_to_string(path).map_err(|error| format!("--unit {}: {error}", path.display()))?
        }
        None => deploy::unit::SHIPPED_UNIT.to_owned(),
    };
    let station = Identity::load_or_generate(&config_dir, Role::Station)?;
    let mut trust = TrustFile::open(&config_dir, Role::Agent)?;
    let scratch = std::env::temp_dir().join(format!("station-deploy-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).map_err(|error| format!("{}: {error}", scratch.display()))?;
    let context = DeployContext {
        release,
        unit_template,
        station,
        trusted_agents: trust.fingerprints(),
        pair: args.pair,
        ssh: SshOptions {
            config: args.ssh_config.clone(),
            connect_timeout_s: 10,
            control_dir: Some(scratch.clone()),
        },
        check_timeout: Duration::from_secs_f64(args.check_timeout),
        scratch: scratch.clone(),
    };
    if args.dry_run {
        println!(
            "{} (release {}, sha256 {}) to {} robot(s); nothing is run",
            context.release.version,
            context.release.id,
            context.release.sha256,
            robots.len()
        );
        for robot in &robots {
            println!("\n{} ({}):", robot.name, robot.ssh_destination);
            for line in deploy::dry_run(robot, &context) {
                println!("  {line}");
            }
        }
        let _ = std::fs::remove_dir_all(&scratch);
        return Ok(ExitCode::SUCCESS);
    }

    println!(
        "deploying {} (release {}) to {} robot(s)",
        context.release.version,
        context.release.id,
        robots.len()
    );
    let names: Vec<String> = robots.iter().map(|robot| robot.name.clone()).collect();
    let mut board = progress::Board::new(names.clone(), std::io::stdout().is_terminal());
    let (sender, receiver) = mpsc::channel::<(usize, Event)>();
    let started = Instant::now();
    let results = std::thread::scope(|scope| {
        for (index, robot) in robots.iter().enumerate() {
            let sender = sender.clone();
            let context = &context;
            scope.spawn(move || {
                let report = |event: Progress| {
                    let _ = sender.send((index, Event::Progress(event)));
                };
                let timed = deploy::timed(|| deploy::deploy_robot(robot, context, &report));
                let _ = sender.send((index, Event::Finished(timed.result, timed.elapsed)));
            });
        }
        drop(sender);
        let step_started = vec![started; names.len()];
        let mut results: Vec<Option<Result<deploy::Deployed, deploy::DeployFailure>>> =
            vec![None; names.len()];
        while let Ok((index, event)) = receiver.recv() {
            let elapsed: Vec<Duration> = step_started.iter().map(Instant::elapsed).collect();
            match event {
                Event::Progress(progress) => board.update(index, &progress, &elapsed),
                Event::Finished(result, took) => {
                    let text = progress::result_text(&result, &context.release.version, took);
                    board.finish(index, text, &elapsed);
                    if let Some(slot) = results.get_mut(index) {
                        *slot = Some(result);
                    }
                }
            }
        }
        results
    });
    let _ = std::fs::remove_dir_all(&scratch);
    let results: Vec<_> = results
        .into_iter()
        .map(|result| {
            result.unwrap_or_else(|| {
                Err(deploy::DeployFailure {
                    step: deploy::Step::Connect,
                    error: "the robot's deploy thread ended without a result".to_owned(),
                    rollback: deploy::Rollback::NothingChanged,
                })
            })
        })
        .collect();
    let mut newly_paired = false;
    for deployed in results.iter().flatten() {
        if deployed.newly_paired {
            newly_paired |= trust.add(deployed.fingerprint);
        }
    }
    if newly_paired {
        trust.save()?;
        println!("pinned the new agents in {}", trust.path().display());
    }
    println!(
        "\n{}",
        progress::summary(&names, &results, &context.release.version)
    );
    println!("took {:.1} s", started.elapsed().as_secs_f64());
    if results.iter().all(Result::is_ok) {
        Ok(ExitCode::SUCCESS)
    } else {
        Ok(ExitCode::FAILURE)
    }
}

enum Event {
    Progress(Progress),
    Finished(Result<deploy::Deployed, deploy::DeployFailure>, Duration),
}
