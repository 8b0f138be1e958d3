//! `station deploy ROBOT…`: put one agent build on several robots at once, each side by side with the
//! agent it replaces, switched atomically, restarted, checked, and rolled back when anything fails.
//!
//! Per robot, in order (each a [`Step`], named in every failure): `connect` (ssh; make the release
//! directory, note what is installed), `copy` (scp the binary and the rendered unit, check the SHA-256),
//! `trust` (the new binary pins this station in the agent's trust list and prints the agent's
//! fingerprint, compared with the inventory's or the station's pinned one), `unit` (install it, keep the
//! old one), `switch` (`bin/agent` renamed to the new release), `restart` (`systemctl restart`) and
//! `check` (the agent answers on the link with the pinned fingerprint and this station's protocol, and
//! the service's main process runs the new binary). A failure in `unit` or later rolls back: old link,
//! old unit, restart, and a check that the old agent answers again. Nothing before `unit` touches the
//! running agent (the trust list only gains this station).

pub mod progress;
pub mod scripts;
pub mod unit;

use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use link::{BlockingStationLink, ClientSettings, ControlState, Fingerprint, Identity, TrustStore};
use sha2::{Digest, Sha256};

use crate::fleet::ssh::{self, describe};
use crate::fleet::{RobotEntry, SshOptions};
use scripts::Previous;

/// One step of a robot's deploy.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Step {
    /// ssh to the robot, make the release directory, read what is installed.
    Connect,
    /// scp the binary and the unit, check the copy's SHA-256.
    Copy,
    /// Pin this station on the robot, read the agent's fingerprint.
    Trust,
    /// Install the systemd unit (the old one kept).
    Unit,
    /// Point `bin/agent` at the new release.
    Switch,
    /// `systemctl restart`.
    Restart,
    /// The new agent answers as expected.
    Check,
}

impl Step {
    /// Every step in order.
    pub const ALL: [Step; 7] = [
        Step::Connect,
        Step::Copy,
        Step::Trust,
        Step::Unit,
        Step::Switch,
        Step::Restart,
        Step::Check,
    ];

    /// Its name, as the operator reads it.
    pub fn name(self) -> &'static str {
        match self {
            Step::Connect => "connect",
            Step::Copy => "copy",
            Step::Trust => "trust",
            Step::Unit => "unit",
            Step::Switch => "switch",
            Step::Restart => "restart",
            Step::Check => "check",
        }
    }

    /// Its position, 1-based.
    pub fn number(self) -> usize {
        Step::ALL.iter().position(|step| *step == self).unwrap_or(0) + 1
    }

    /// Whether a failure here leaves something to roll back.
    fn changes_the_running_agent(self) -> bool {
        matches!(self, Step::Unit | Step::Switch | Step::Restart | Step::Check)
    }
}

impl fmt::Display for Step {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        formatter.write_str(self.name())
    }
}

/// The build being deployed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Release {
    /// The binary on this machine.
    pub binary: PathBuf,
    /// Its SHA-256, hex.
    pub sha256: String,
    /// The release's name on the robot: the first 12 hex digits of the SHA-256.
    pub id: String,
    /// What `BINARY --version` prints (`agent 0.1.0`).
    pub version: String,
}

impl Release {
    /// Hash `binary` and ask it for its version (the NAO build is a static x86-64 binary, so it runs
    /// here too).
    pub fn from_binary(binary: &Path) -> Result<Self, String> {
        let mut file =
            std::fs::File::open(binary).map_err(|error| format!("--binary {}: {error}", binary.display()))?;
        let mut hasher = Sha256::new();
        let mut buffer = vec![0_u8; 1 << 16];
        loop {
            let read = file
                .read(&mut buffer)
                .map_err(|error| format!("--binary {}: {error}", binary.display()))?;
            if read == 0 {
                break;
            }
            hasher.update(&buffer[..read]);
        }
        let sha256: String = hasher
            .finalize()
            .iter()
            .map(|byte| format!("{byte:02x}"))
            .collect();
        let output = Command::new(binary)
            .arg("--version")
            .output()
            .map_err(|error| format!("cannot run {} --version: {error}", binary.display()))?;
        let version = String::from_utf8_lossy(&output.stdout).trim().to_owned();
        if !output.status.success() || !version.starts_with("agent ") {
            return Err(format!(
                "{} --version printed {version:?} (status {}): not an agent binary",
                binary.display(),
                output.status
            ));
        }
        Ok(Release {
            binary: binary.to_owned(),
            id: sha256[..12].to_owned(),
            sha256,
            version,
        })
    }
}

/// Build the NAO agent with `./x nao` in the checkout at `source` (its output goes to stderr) and return
/// the binary's path.
pub fn build_nao_agent(source: &Path) -> Result<PathBuf, String> {
    let script = source.join("x");
    if !script.is_file() {
        return Err(format!(
            "{} is not the project's checkout (no ./x there): run station deploy from it, give --source DIR, \
             or give --binary PATH",
            source.display()
        ));
    }
    let status = Command::new("bash")
        .arg(&script)
        .arg("nao")
        .current_dir(source)
        .stdout(std::process::Stdio::inherit())
        .status()
        .map_err(|error| format!("cannot run {} nao: {error}", script.display()))?;
    if !status.success() {
        return Err(format!("{} nao failed ({status})", script.display()));
    }
    Ok(source.join(NAO_BINARY))
}

/// Where `./x nao` leaves the agent, relative to the checkout.
pub const NAO_BINARY: &str = "target/nao/x86_64-unknown-linux-gnu/release/agent";

/// Everything a robot's deploy needs besides the robot.
#[derive(Debug, Clone)]
pub struct DeployContext {
    /// The build.
    pub release: Release,
    /// The unit template (the shipped one unless `--unit`).
    pub unit_template: String,
    /// This station's identity (its fingerprint goes into the robot's trust list; the check connects
    /// with it).
    pub station: Identity,
    /// The agents this station pins (`trusted-agents.txt`).
    pub trusted_agents: Vec<Fingerprint>,
    /// `--pair`: accept a robot whose agent this station does not pin yet.
    pub pair: bool,
    /// ssh and scp options.
    pub ssh: SshOptions,
    /// How long the check waits for the restarted agent.
    pub check_timeout: Duration,
    /// A local directory for the rendered units.
    pub scratch: PathBuf,
}

/// A robot deployed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Deployed {
    /// The agent's fingerprint.
    pub fingerprint: Fingerprint,
    /// The service's main process.
    pub pid: String,
    /// The station did not pin this agent before (`--pair`); the caller adds it to the trust file.
    pub newly_paired: bool,
}

/// What a roll-back achieved.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Rollback {
    /// The step failed before anything the running agent uses was changed.
    NothingChanged,
    /// The previous link and unit are back and the service was restarted; `answers` says whether the
    /// previous agent then answered on the link.
    Restored {
        /// Whether the previous agent answers.
        answers: bool,
        /// For the operator.
        detail: String,
    },
    /// The roll-back itself failed: the robot needs a person.
    Failed(String),
}

impl fmt::Display for Rollback {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Rollback::NothingChanged => formatter.write_str("the installed agent was not touched"),
            Rollback::Restored { detail, .. } => write!(formatter, "rolled back: {detail}"),
            Rollback::Failed(error) => {
                write!(formatter, "ROLL-BACK FAILED ({error}); check the robot by hand")
            }
        }
    }
}

/// A robot whose deploy failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DeployFailure {
    /// The step that failed.
    pub step: Step,
    /// Why.
    pub error: String,
    /// What the roll-back did.
    pub rollback: Rollback,
}

impl fmt::Display for DeployFailure {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            formatter,
            "failed at {}: {}; {}",
            self.step, self.error, self.rollback
        )
    }
}

/// Progress of one robot, for the progress lines.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Progress {
    /// This step started.
    Step(Step),
    /// A failure is being rolled back.
    RollingBack(Step),
}

struct Installed {
    previous: Previous,
    had_unit: bool,
}

/// Deploy `context.release` to `robot`, reporting each step to `progress`. Every command of the deploy
/// goes over one shared SSH connection, opened at `connect` and closed at the end.
pub fn deploy_robot(
    robot: &RobotEntry,
    context: &DeployContext,
    progress: &dyn Fn(Progress),
) -> Result<Deployed, DeployFailure> {
    progress(Progress::Step(Step::Connect));
    if let Err(error) = context.ssh.open_master(robot) {
        return Err(DeployFailure {
            step: Step::Connect,
            error: error.to_string(),
            rollback: Rollback::NothingChanged,
        });
    }
    let result = deploy_over(robot, context, progress);
    context.ssh.close_master(robot);
    result
}

fn deploy_over(
    robot: &RobotEntry,
    context: &DeployContext,
    progress: &dyn Fn(Progress),
) -> Result<Deployed, DeployFailure> {
    let fail = |step: Step, error: String| DeployFailure {
        step,
        error,
        rollback: Rollback::NothingChanged,
    };
    let id = &context.release.id;
    let answer = ssh::run(context.ssh.ssh(robot, &scripts::connect(robot, id)))
        .map_err(|error| fail(Step::Connect, error.to_string()))?;
    let (previous, had_unit) =
        scripts::parse_connect(&answer, robot).map_err(|error| fail(Step::Connect, error))?;
    let installed = Installed { previous, had_unit };

    progress(Progress::Step(Step::Copy));
    let unit_file = render_unit(robot, context).map_err(|error| fail(Step::Copy, error))?;
    let release_dir = scripts::release_dir(robot, id);
    for command in copy_commands(robot, context, &unit_file) {
        ssh::run(command).map_err(|error| fail(Step::Copy, error.to_string()))?;
    }
    ssh::run(
        context
            .ssh
            .ssh(robot, &scripts::verify_copy(robot, id, &context.release.sha256)),
    )
    .map_err(|error| fail(Step::Copy, error.to_string()))?;

    progress(Progress::Step(Step::Trust));
    let station = context.station.fingerprint().to_string();
    let printed = ssh::run(context.ssh.ssh(robot, &scripts::trust(robot, id, &station)))
        .map_err(|error| fail(Step::Trust, error.to_string()))?;
    let (fingerprint, newly_paired) =
        judge_fingerprint(robot, context, &printed).map_err(|error| fail(Step::Trust, error))?;

    let live = |step: Step| -> Result<(), String> {
        progress(Progress::Step(step));
        let script = match step {
            Step::Unit => scripts::install_unit(robot, id),
            Step::Switch => scripts::switch(robot, id),
            _ => scripts::restart(robot),
        };
        ssh::run(context.ssh.ssh(robot, &script))
            .map(|_| ())
            .map_err(|error| error.to_string())
    };
    let mut outcome = Ok(String::new());
    let mut failed_at = Step::Check;
    for step in [Step::Unit, Step::Switch, Step::Restart] {
        if let Err(error) = live(step) {
            failed_at = step;
            outcome = Err(error);
            break;
        }
    }
    if outcome.is_ok() {
        progress(Progress::Step(Step::Check));
        outcome = check(robot, context, fingerprint, &release_dir);
    }
    match outcome {
        Ok(pid) => Ok(Deployed {
            fingerprint,
            pid,
            newly_paired,
        }),
        Err(error) => {
            progress(Progress::RollingBack(failed_at));
            let rollback = if failed_at.changes_the_running_agent() {
                roll_back(robot, context, &installed, fingerprint, failed_at)
            } else {
                Rollback::NothingChanged
            };
            Err(DeployFailure {
                step: failed_at,
                error,
                rollback,
            })
        }
    }
}

fn render_unit(robot: &RobotEntry, context: &DeployContext) -> Result<PathBuf, String> {
    let text = unit::render(&context.unit_template, robot)?;
    let path = context.scratch.join(format!("{}.service", robot.name));
    std::fs::write(&path, text).map_err(|error| format!("{}: {error}", path.display()))?;
    Ok(path)
}

fn copy_commands(robot: &RobotEntry, context: &DeployContext, unit_file: &Path) -> Vec<Command> {
    let release_dir = scripts::release_dir(robot, &context.release.id);
    vec![
        context.ssh.copy_to(
            robot,
            &context.release.binary,
            &format!("{release_dir}/agent.partial"),
        ),
        context
            .ssh
            .copy_to(robot, unit_file, &format!("{release_dir}/{}", unit::UNIT_NAME)),
    ]
}

/// The agent's fingerprint from the trust step's output, against the inventory's pin and the station's
/// trust list. Returns it and whether the station must pin it now (`--pair`).
fn judge_fingerprint(
    robot: &RobotEntry,
    context: &DeployContext,
    printed: &str,
) -> Result<(Fingerprint, bool), String> {
    let fingerprint: Fingerprint = printed
        .lines()
        .rev()
        .find_map(|line| line.trim().parse().ok())
        .ok_or_else(|| format!("the agent printed no fingerprint ({:?})", printed.trim()))?;
    if let Some(pinned) = robot.fingerprint
        && pinned != fingerprint
    {
        return Err(format!(
            "the agent's key is {fingerprint}, but the inventory pins {pinned}: the robot's key changed \
             (a re-imaged robot, or another machine at {}); fix the inventory only if you know why",
            robot.host
        ));
    }
    let trusted = context.trusted_agents.contains(&fingerprint);
    if !trusted && !context.pair {
        return Err(format!(
            "this station does not pin the agent {fingerprint}: run `station pair --accept {fingerprint}`, \
             or deploy with --pair"
        ));
    }
    Ok((fingerprint, !trusted))
}

/// What an agent said on the link.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Answer {
    /// This station's control state after the handshake.
    pub control: ControlState,
    /// The agent's software from its `Hello`.
    pub software: Option<String>,
}

/// Connect to `robot`'s agent pinned to `fingerprint`; `Ok` with its answer once the handshake
/// finished, `Err` with the link's last error otherwise.
pub fn link_answer(
    robot: &RobotEntry,
    station: &Identity,
    fingerprint: Fingerprint,
    timeout: Duration,
) -> Result<Answer, String> {
    let address = robot.agent_address()?;
    let mut settings = ClientSettings::new(
        address,
        station.clone(),
        TrustStore::with([fingerprint]),
        crate::link_client::station_hello(),
    );
    settings.backoff = link::Backoff::new(Duration::from_millis(100), Duration::from_millis(500));
    let link = BlockingStationLink::start(settings).map_err(|error| error.to_string())?;
    let control = link.wait_for_handshake(timeout);
    if control == ControlState::NotConnected {
        let reason = link
            .statistics()
            .last_error
            .unwrap_or_else(|| "no answer".to_owned());
        return Err(format!(
            "the agent at {address} did not answer within {:.0} s ({reason})",
            timeout.as_secs_f64()
        ));
    }
    Ok(Answer {
        control,
        software: link.agent_software(),
    })
}

fn check(
    robot: &RobotEntry,
    context: &DeployContext,
    fingerprint: Fingerprint,
    release_dir: &str,
) -> Result<String, String> {
    let answer = link_answer(robot, &context.station, fingerprint, context.check_timeout)?;
    match answer.control {
        ControlState::TelemetryOnly(reason) => {
            return Err(format!(
                "the agent answers but speaks another protocol than this station ({reason})"
            ));
        }
        ControlState::NotConnected => return Err("the agent did not answer".to_owned()),
        ControlState::Allowed | ControlState::ReadOnly { .. } => {}
    }
    if answer.software.as_deref() != Some(context.release.version.as_str()) {
        return Err(format!(
            "the agent answers as {:?}, not {:?}",
            answer.software.unwrap_or_default(),
            context.release.version
        ));
    }
    let script = scripts::running_binary(robot, &context.release.id);
    let pid = ssh::run(context.ssh.ssh(robot, &script)).map_err(|error| {
        format!("the agent answers, but the service is not running {release_dir}/agent: {error}")
    })?;
    Ok(pid.trim().to_owned())
}

fn roll_back(
    robot: &RobotEntry,
    context: &DeployContext,
    installed: &Installed,
    fingerprint: Fingerprint,
    failed_at: Step,
) -> Rollback {
    let restarted = matches!(failed_at, Step::Restart | Step::Check);
    let script = scripts::rollback(robot, &installed.previous, installed.had_unit, restarted);
    if let Err(error) = ssh::run(context.ssh.ssh(robot, &script)) {
        return Rollback::Failed(error.to_string());
    }
    let Previous::Link(target) = &installed.previous else {
        return Rollback::Restored {
            answers: false,
            detail: "no agent was installed before; the new one is removed and the service stopped".into(),
        };
    };
    match link_answer(robot, &context.station, fingerprint, context.check_timeout) {
        Ok(answer) => Rollback::Restored {
            answers: true,
            detail: format!(
                "the previous agent ({target}) runs and answers as {}",
                answer.software.unwrap_or_else(|| "an unknown version".to_owned())
            ),
        },
        Err(error) => Rollback::Restored {
            answers: false,
            detail: format!("the previous agent ({target}) is restored but does not answer: {error}"),
        },
    }
}

/// What `--dry-run` prints for `robot`: every command in order, none run.
pub fn dry_run(robot: &RobotEntry, context: &DeployContext) -> Vec<String> {
    let id = &context.release.id;
    let station = context.station.fingerprint().to_string();
    let unit_file = context.scratch.join(format!("{}.service", robot.name));
    let ssh = |script: String| describe(&context.ssh.ssh(robot, &script));
    let mut lines = vec![format!("{}: {}", Step::Connect, ssh(scripts::connect(robot, id)))];
    for command in copy_commands(robot, context, &unit_file) {
        lines.push(format!("{}: {}", Step::Copy, describe(&command)));
    }
    lines.push(format!(
        "{}: {}",
        Step::Copy,
        ssh(scripts::verify_copy(robot, id, &context.release.sha256))
    ));
    lines.push(format!(
        "{}: {}",
        Step::Trust,
        ssh(scripts::trust(robot, id, &station))
    ));
    lines.push(format!(
        "{}: {}",
        Step::Unit,
        ssh(scripts::install_unit(robot, id))
    ));
    lines.push(format!("{}: {}", Step::Switch, ssh(scripts::switch(robot, id))));
    lines.push(format!("{}: {}", Step::Restart, ssh(scripts::restart(robot))));
    lines.push(format!(
        "{}: connect to the agent at {}:{} pinned to its fingerprint, within {:.0} s; then {}",
        Step::Check,
        robot.host,
        robot.agent_port,
        context.check_timeout.as_secs_f64(),
        ssh(scripts::running_binary(robot, id))
    ));
    lines.push(format!(
        "on failure from {} on: the previous link and unit back, systemctl restart, and the same check",
        Step::Unit
    ));
    lines
}

/// How long a robot's deploy took, for the summary.
#[derive(Debug, Clone)]
pub struct Timed<T> {
    /// The result.
    pub result: T,
    /// Wall time.
    pub elapsed: Duration,
}

/// Run `work` and time it.
pub fn timed<T>(work: impl FnOnce() -> T) -> Timed<T> {
    let started = Instant::now();
    let result = work();
    Timed {
        result,
        elapsed: started.elapsed(),
    }
}
