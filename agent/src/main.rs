//! The `agent` binary: load or create the agent's keys, start the body loop and the QUIC server, and run
//! until interrupted. See the library documentation and `docs/agent.md`.

use std::process::ExitCode;

use agent::body::Body;
use agent::body::lola::LolaBody;
use agent::cli::{AgentCli, BodyKind};
use agent::executor::ExecutorConfig;
use agent::server::{AgentSettings, RunningAgent};
use clap::Parser;
use link::{Fingerprint, Identity, Role, TrustStore};

fn main() -> ExitCode {
    let cli = AgentCli::parse();
    agent::log::enable();
    match run(cli) {
        Ok(code) => code,
        Err(message) => {
            eprintln!("agent: {message}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: AgentCli) -> Result<ExitCode, String> {
    let directory = cli.config_directory();
    let identity = Identity::load_or_generate(&directory, Role::Agent).map_err(|error| error.to_string())?;
    if cli.print_fingerprint {
        println!("{}", identity.fingerprint());
        return Ok(ExitCode::SUCCESS);
    }
    let trust = TrustStore::load(&directory, Role::Station).map_err(|error| error.to_string())?;
    if !cli.trust.is_empty() {
        for text in &cli.trust {
            let fingerprint: Fingerprint =
                text.parse().map_err(|error: link::LinkError| error.to_string())?;
            trust.add(fingerprint);
        }
        trust
            .save(&directory, Role::Station)
            .map_err(|error| error.to_string())?;
    }
    let body: Box<dyn Body> = match cli.body {
        BodyKind::Lola => Box::new(LolaBody::new(&cli.lola_socket)),
        BodyKind::Sim => {
            let course = sim::Course::parse(&cli.terrain).map_err(|error| error.to_string())?;
            let config = sim::SimConfig {
                course,
                seed: cli.seed,
                ..sim::SimConfig::default()
            };
            Box::new(agent::body::sim::SimBody::new(config).map_err(|error| error.to_string())?)
        }
        BodyKind::StandIn => Box::new(agent::body::stand_in::StandInBody::new()),
    };
    let settings = AgentSettings {
        listen: cli.listen,
        identity: identity.clone(),
        trust: trust.clone(),
        executor: ExecutorConfig::default(),
    };
    let agent = RunningAgent::start(body, settings).map_err(|error| error.to_string())?;
    eprintln!(
        "agent: listening on {} with fingerprint {}, trusting {} station(s)",
        agent.local_addr(),
        identity.fingerprint(),
        trust.fingerprints().len()
    );
    // The body thread reports its scheduling as its first act; a short wait is enough to print it.
    for _ in 0..50 {
        if let Some(scheduling) = agent.body_scheduling() {
            eprintln!("agent: body thread runs with {scheduling}");
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    wait_for_interrupt();
    let statistics = agent.statistics();
    eprintln!(
        "agent: stopping after {} cycles ({} missed, {} late)",
        statistics.cycles, statistics.missed_cycles, statistics.late_cycles
    );
    agent.stop();
    Ok(ExitCode::SUCCESS)
}

fn wait_for_interrupt() {
    let Ok(runtime) = tokio::runtime::Builder::new_current_thread().enable_all().build() else {
        // Without a runtime for the signal, run until killed.
        loop {
            std::thread::park();
        }
    };
    runtime.block_on(async {
        let mut terminate = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()).ok();
        tokio::select! {
            _ = tokio::signal::ctrl_c() => {}
            _ = async {
                match terminate.as_mut() {
                    Some(signal) => { signal.recv().await; }
                    None => std::future::pending::<()>().await,
                }
            } => {}
        }
    });
}
