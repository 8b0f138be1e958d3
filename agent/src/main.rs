//! The `agent` binary: load or create the agent's keys, start the body loop and the QUIC server, and run
//! until interrupted. See the library documentation and `docs/agent.md`.

use std::process::ExitCode;
use std::time::{Duration, Instant, SystemTime};

use agent::body::Body;
use agent::body::lola::LolaBody;
use agent::cli::{AgentCli, BodyKind};
use agent::server::{AgentSettings, RunningAgent};
use agent::status::{self, Status, StatusPublisher, StatusReport, StatusSetup};
use clap::Parser;
use link::{Fingerprint, Identity, Role, TrustStore};
use robot::executor::ExecutorConfig;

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

/// The simulator body of `--body sim`, in development builds.
#[cfg(feature = "sim")]
fn simulator_body(cli: &AgentCli) -> Result<Box<dyn Body>, String> {
    let course = sim::Course::parse(&cli.terrain).map_err(|error| error.to_string())?;
    let config = sim::SimConfig {
        course,
        seed: cli.seed,
        ..sim::SimConfig::default()
    };
    Ok(Box::new(
        agent::body::sim::SimBody::new(config).map_err(|error| error.to_string())?,
    ))
}

/// The NAO build has no simulator: say so rather than fail obscurely.
#[cfg(not(feature = "sim"))]
fn simulator_body(_cli: &AgentCli) -> Result<Box<dyn Body>, String> {
    Err(
        "--body sim: this agent was built without the simulator (the NAO build, \
         `--no-default-features`); use --body lola on the robot, or a development build"
            .to_owned(),
    )
}

fn run(cli: AgentCli) -> Result<ExitCode, String> {
    if cli.status {
        return print_status(&cli);
    }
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
    let Some(kind) = cli.body else {
        return Err("--body is required to run the agent (lola, sim or stand-in)".to_owned());
    };
    // Before any thread exists, so that every thread's stack is locked as it is made.
    let memory = agent::server::realtime::lock_memory();
    eprintln!("agent: {memory}");
    let body: Box<dyn Body> = match kind {
        BodyKind::Lola => Box::new(LolaBody::new(&cli.lola_socket)),
        BodyKind::Sim => simulator_body(&cli)?,
        BodyKind::StandIn => Box::new(agent::body::stand_in::StandInBody::new()),
    };
    let settings = AgentSettings {
        listen: cli.listen,
        identity: identity.clone(),
        trust: trust.clone(),
        executor: ExecutorConfig::default(),
    };
    let body_name = body.name();
    let agent = RunningAgent::start(body, settings).map_err(|error| error.to_string())?;
    eprintln!(
        "agent: listening on {} with fingerprint {}, trusting {} station(s)",
        agent.local_addr(),
        identity.fingerprint(),
        trust.fingerprints().len()
    );
    // The body thread reports its scheduling as its first act; a short wait is enough to print it.
    let mut scheduling = "scheduling unknown (the body thread did not report it)".to_owned();
    for _ in 0..50 {
        if let Some(reported) = agent.body_scheduling() {
            eprintln!("agent: body thread runs with {reported}");
            scheduling = reported.to_string();
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let setup = StatusSetup {
        started: Instant::now(),
        body: body_name.to_owned(),
        scheduling,
        memory: memory.to_string(),
    };
    let mut publisher = StatusPublisher::new(status::path_to_write(cli.status_file.as_deref()));
    stop_when_signalled(&agent, &mut || publisher.publish(&snapshot(&agent, &setup)));
    publisher.finish(&snapshot(&agent, &setup));
    agent.stop();
    Ok(ExitCode::SUCCESS)
}

fn snapshot(agent: &RunningAgent, setup: &StatusSetup) -> Status {
    Status::from_agent(setup, &agent.statistics(), &agent.state())
}

/// `agent --status`: print the running agent's status file for a person; exit 0 only if it is running.
fn print_status(cli: &AgentCli) -> Result<ExitCode, String> {
    let path = status::path_to_read(cli.status_file.as_deref());
    let status = status::read(&path).map_err(|error| error.to_string())?;
    let report = StatusReport {
        status: &status,
        path: &path,
        age: status.age(SystemTime::now()),
    };
    println!("{report}");
    Ok(if report.is_live() {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// The longest a controlled stop may take before the agent relaxes the robot and exits anyway.
const STOP_BUDGET: Duration = Duration::from_millis(3500);

/// Wait for SIGTERM or SIGINT, calling `every_second` meanwhile (the status file), then stop in a
/// controlled way: sit down and relax (within [`STOP_BUDGET`]), close the station link with the reason
/// "agent stopping", and return. A second signal relaxes the robot at once.
fn stop_when_signalled(agent: &RunningAgent, every_second: &mut dyn FnMut()) {
    let Ok(runtime) = tokio::runtime::Builder::new_current_thread().enable_all().build() else {
        // Without a runtime for the signals, run until killed.
        loop {
            std::thread::park();
        }
    };
    runtime.block_on(async {
        let mut terminate = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()).ok();
        let mut interrupt = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::interrupt()).ok();
        let mut signalled = async || {
            tokio::select! {
                _ = async { match interrupt.as_mut() { Some(signal) => { signal.recv().await; } None => std::future::pending::<()>().await } } => {}
                _ = async { match terminate.as_mut() { Some(signal) => { signal.recv().await; } None => std::future::pending::<()>().await } } => {}
            }
        };
        let publishing = async {
            let mut ticks = tokio::time::interval(status::STATUS_INTERVAL);
            ticks.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
            loop {
                ticks.tick().await;
                every_second();
            }
        };
        tokio::select! {
            () = signalled() => {}
            () = publishing => {}
        }
        eprintln!("agent: stop requested: sitting the robot down and relaxing it (a second signal relaxes at once)");
        agent.begin_shutdown();
        let started = Instant::now();
        let seated = async {
            while !agent.shutdown_complete() && started.elapsed() < STOP_BUDGET {
                tokio::time::sleep(Duration::from_millis(10)).await;
            }
        };
        tokio::select! {
            () = seated => {}
            () = signalled() => eprintln!("agent: second stop signal: relaxing at once"),
        }
        if !agent.shutdown_complete() {
            agent.relax_now();
        }
        // Two body cycles, so that the relaxed actuation reaches the robot before the loop stops.
        tokio::time::sleep(Duration::from_millis(30)).await;
        eprintln!("agent: robot relaxed after {:.1} s; closing the station link", started.elapsed().as_secs_f32());
        agent.close_link();
        // Let the close reach the station.
        tokio::time::sleep(Duration::from_millis(50)).await;
    });
}
