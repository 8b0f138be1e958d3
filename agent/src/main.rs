//! The `agent` binary: load or create the agent's keys, start the body loop and the QUIC server, and run
//! until interrupted, following the trusted-stations file meanwhile (a revoked station's connection is
//! closed within a second of the edit, at once on SIGHUP). See the library documentation and
//! `docs/agent.md`.

use std::path::Path;
use std::process::ExitCode;
use std::time::{Duration, Instant, SystemTime};

use agent::body::Body;
use agent::body::lola::LolaBody;
use agent::cli::{AgentCli, BodyKind};
use agent::server::{AgentSettings, RunningAgent};
use agent::status::{self, Status, StatusPublisher, StatusReport, StatusSetup};
use clap::Parser;
use link::{Fingerprint, Identity, Role, TrustFile, TrustFileWatch, TrustStore};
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
    let mut config = sim::SimConfig {
        course,
        seed: cli.seed,
        // A stand-in for the robot in real time: its arms move (fall protection's poses).
        arms: if cli.rigid_arms {
            sim::ArmModel::Rigid
        } else {
            sim::ArmModel::Actuated
        },
        ..sim::SimConfig::default()
    };
    if cli.no_pushes {
        config.disturbances.push_rate = 0.0;
    }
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
    edit_trust(&cli, &directory)?;
    let Some(kind) = cli.body else {
        // `--trust` or `--revoke` alone: the edit is done (a running agent follows the file).
        return Ok(ExitCode::SUCCESS);
    };
    // Before any thread exists, so that every thread's stack is locked as it is made.
    let memory = agent::server::realtime::lock_memory();
    eprintln!("agent: {memory}");
    let trust = TrustStore::load(&directory, Role::Station).map_err(|error| error.to_string())?;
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
    let _beacon = start_beacon(&cli, &identity, agent.local_addr().port());
    let mut publisher = StatusPublisher::new(status::path_to_write(cli.status_file.as_deref()));
    let trust_watch = TrustFileWatch::new(&directory, Role::Station, trust);
    stop_when_signalled(&agent, trust_watch, &mut || {
        publisher.publish(&snapshot(&agent, &setup))
    });
    publisher.finish(&snapshot(&agent, &setup));
    agent.stop();
    Ok(ExitCode::SUCCESS)
}

/// The discovery beacon, if `--beacon` asked for one; a sender that cannot start is logged, not fatal.
fn start_beacon(cli: &AgentCli, identity: &Identity, link_port: u16) -> Option<agent::beacon::BeaconSender> {
    if cli.beacon.is_empty() {
        return None;
    }
    let name = cli.name.clone().unwrap_or_else(agent::beacon::host_name);
    match agent::beacon::BeaconSender::start(identity.clone(), cli.beacon.clone(), name.clone(), link_port) {
        Ok(sender) => {
            let destinations: Vec<String> = cli.beacon.iter().map(ToString::to_string).collect();
            eprintln!(
                "agent: beacon as {name} to {} every second",
                destinations.join(", ")
            );
            Some(sender)
        }
        Err(error) => {
            eprintln!("agent: no beacon ({error}); the agent runs on");
            None
        }
    }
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

/// Apply `--trust` and `--revoke` to the trusted-stations file, keeping its comments and order. Nothing
/// is written if any of them is refused (a bad fingerprint, or revoking one that is not trusted).
fn edit_trust(cli: &AgentCli, directory: &Path) -> Result<(), String> {
    if cli.trust.is_empty() && cli.revoke.is_empty() {
        return Ok(());
    }
    let mut file = TrustFile::open(directory, Role::Station).map_err(|error| error.to_string())?;
    let parse = |text: &String| -> Result<Fingerprint, String> {
        text.parse().map_err(|error: link::LinkError| error.to_string())
    };
    let mut done = Vec::new();
    for text in &cli.trust {
        let fingerprint = parse(text)?;
        if file.add(fingerprint) {
            done.push(format!("trusting station {fingerprint}"));
        } else {
            done.push(format!("station {fingerprint} was already trusted"));
        }
    }
    for text in &cli.revoke {
        let fingerprint = parse(text)?;
        if !file.remove(fingerprint) {
            return Err(format!(
                "--revoke {fingerprint}: that station is not in {}; nothing changed",
                file.path().display()
            ));
        }
        done.push(format!(
            "revoked station {fingerprint}; a running agent closes its connection within a second"
        ));
    }
    file.save().map_err(|error| error.to_string())?;
    for line in done {
        eprintln!("agent: {line} ({})", file.path().display());
    }
    Ok(())
}

/// How often the running agent looks at the trusted-stations file's metadata.
const TRUST_POLL: Duration = Duration::from_secs(1);

/// Reload the trusted stations if the file changed (or at once, when `forced` by SIGHUP), and say what
/// changed. A refused file (a bad line, open to other users) leaves the stations trusted so far.
fn follow_trust(watch: &mut TrustFileWatch, forced: bool) {
    let result = if forced {
        Some(watch.reload())
    } else {
        watch.poll()
    };
    let path = watch.path();
    match result {
        None => {}
        Some(Ok(change)) => {
            for station in &change.removed {
                agent::log::line(format_args!(
                    "station {station} revoked ({}): its connection, if any, is closed",
                    path.display()
                ));
            }
            for station in &change.added {
                agent::log::line(format_args!("station {station} now trusted ({})", path.display()));
            }
            if forced && change.is_empty() {
                agent::log::line(format_args!(
                    "trusted stations reloaded: unchanged ({})",
                    path.display()
                ));
            }
        }
        Some(Err(error)) => agent::log::line(format_args!(
            "trusted stations not reloaded, the previous list stays in force: {error}"
        )),
    }
}

/// The longest a controlled stop may take before the agent relaxes the robot and exits anyway.
const STOP_BUDGET: Duration = Duration::from_millis(3500);

/// Follow the trusted-stations file (every [`TRUST_POLL`], and on SIGHUP) and call `every_second` (the
/// status file) until SIGTERM or SIGINT, then stop in a controlled way: sit down and relax (within
/// [`STOP_BUDGET`]), close the station link with the reason "agent stopping", and return. A second
/// signal relaxes the robot at once.
fn stop_when_signalled(agent: &RunningAgent, mut trust: TrustFileWatch, every_second: &mut dyn FnMut()) {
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
        let mut hangup = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::hangup()).ok();
        // One tick for both: the status file and the trust file are each looked at about once a second.
        let mut poll = tokio::time::interval(TRUST_POLL.min(status::STATUS_INTERVAL));
        poll.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Skip);
        loop {
            tokio::select! {
                () = signalled() => break,
                _ = poll.tick() => {
                    follow_trust(&mut trust, false);
                    every_second();
                }
                _ = async { match hangup.as_mut() { Some(signal) => { signal.recv().await; } None => std::future::pending::<()>().await } } => follow_trust(&mut trust, true),
            }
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
