//! The shell scripts a deploy runs on a robot, one per step, in POSIX sh with `set -e` so that the first
//! failing command ends the step. Every value in them comes from a checked inventory entry
//! ([`crate::fleet::inventory`]: paths and names of a small character set) or from a hash or
//! fingerprint of hex digits, and is single-quoted anyway.
//!
//! Layout on the robot (home `/home/nao`): `agent/releases/ID/agent` (ID: the first 12 hex digits of
//! the binary's SHA-256), `bin/agent` a symbolic link to the live release, `agent/previous.service` the
//! unit as it was before the last deploy.

use crate::fleet::RobotEntry;
use crate::fleet::ssh::quote;

use super::unit::{UNIT_NAME, agent_link};

/// Where a release lives on the robot.
pub fn release_dir(robot: &RobotEntry, id: &str) -> String {
    format!("{}/agent/releases/{id}", robot.home)
}

fn unit_path(robot: &RobotEntry) -> String {
    format!("{}/{UNIT_NAME}", robot.unit_dir)
}

fn backup_path(robot: &RobotEntry) -> String {
    format!("{}/agent/previous.service", robot.home)
}

fn sudo(robot: &RobotEntry) -> &'static str {
    if robot.sudo { "sudo -n " } else { "" }
}

/// `connect`: make the release directory and say what is installed now. Prints `previous link PATH`,
/// `previous file` or `previous none`, then `unit present` or `unit absent`.
pub fn connect(robot: &RobotEntry, id: &str) -> String {
    let link = quote(&agent_link(robot));
    format!(
        "set -e; mkdir -p {release} {bin}; \
         if [ -L {link} ]; then echo \"previous link $(readlink {link})\"; \
         elif [ -e {link} ]; then echo 'previous file'; else echo 'previous none'; fi; \
         if [ -f {unit} ]; then echo 'unit present'; else echo 'unit absent'; fi",
        release = quote(&release_dir(robot, id)),
        bin = quote(&format!("{}/bin", robot.home)),
        unit = quote(&unit_path(robot)),
    )
}

/// `copy` (after scp put `agent.partial` and the unit in the release directory): check the copy's SHA-256
/// and make it the release's executable.
pub fn verify_copy(robot: &RobotEntry, id: &str, sha256: &str) -> String {
    format!(
        "set -e; cd {release}; sum=$(sha256sum agent.partial | cut -d' ' -f1); \
         if [ \"$sum\" != {sha} ]; then echo \"the copied binary has SHA-256 $sum, not {sha}\" >&2; exit 1; fi; \
         chmod 0755 agent.partial; mv -f agent.partial agent",
        release = quote(&release_dir(robot, id)),
        sha = quote(sha256),
    )
}

/// `trust`: the new binary pins this station in the agent's trust list (keeping its other lines) and
/// prints the agent's fingerprint (making the key pair if the robot has none yet).
pub fn trust(robot: &RobotEntry, id: &str, station: &str) -> String {
    let agent = quote(&format!("{}/agent", release_dir(robot, id)));
    let config = quote(&robot.agent_config_dir());
    format!(
        "set -e; {agent} --config-dir {config} --trust {station} >&2; \
         {agent} --config-dir {config} --print-fingerprint",
        station = quote(station),
    )
}

/// `unit`: keep the installed unit for a roll-back, install the release's, reload systemd.
pub fn install_unit(robot: &RobotEntry, id: &str) -> String {
    let unit = quote(&unit_path(robot));
    let backup = quote(&backup_path(robot));
    format!(
        "set -e; rm -f {backup}; if [ -f {unit} ]; then cp -p {unit} {backup}; fi; \
         {sudo}install -m 0644 {new} {unit}; {sudo}systemctl daemon-reload",
        new = quote(&format!("{}/{UNIT_NAME}", release_dir(robot, id))),
        sudo = sudo(robot),
    )
}

/// `switch`: point `bin/agent` at the release with one `rename(2)` (a new link renamed over the old one),
/// so the path is always either the old agent or the new one. An agent installed by hand as a plain
/// file is kept as the release `manual` first.
pub fn switch(robot: &RobotEntry, id: &str) -> String {
    let link = quote(&agent_link(robot));
    let next = quote(&format!("{}.next", agent_link(robot)));
    let manual = quote(&release_dir(robot, "manual"));
    format!(
        "set -e; if [ -e {link} ] && [ ! -L {link} ]; then mkdir -p {manual}; mv -f {link} {manual}/agent; \
         ln -sfn {manual}/agent {link}; fi; \
         ln -sfn {target} {next}; mv -Tf {next} {link}",
        target = quote(&format!("{}/agent", release_dir(robot, id))),
    )
}

/// `restart`: `systemctl restart` (the old agent's controlled stop: it sits the robot down first).
pub fn restart(robot: &RobotEntry) -> String {
    format!("{}systemctl restart {UNIT_NAME}", sudo(robot))
}

/// `check`, on the robot: the service's main process runs the release's binary. Prints its PID.
pub fn running_binary(robot: &RobotEntry, id: &str) -> String {
    format!(
        "set -e; pid=$({sudo}systemctl show -p MainPID --value {UNIT_NAME}); \
         if [ -z \"$pid\" ] || [ \"$pid\" = 0 ]; then echo 'the service has no main process' >&2; exit 1; fi; \
         exe=$(readlink /proc/$pid/exe || true); want=$(readlink -f {agent}); \
         if [ \"$exe\" != \"$want\" ]; then echo \"process $pid runs ${{exe:-an unknown binary}}, not $want\" >&2; exit 1; fi; \
         echo $pid",
        agent = quote(&format!("{}/agent", release_dir(robot, id))),
        sudo = sudo(robot),
    )
}

/// What was installed before the deploy, from [`connect`]'s answer.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Previous {
    /// `bin/agent` was a link to this release binary.
    Link(String),
    /// `bin/agent` was a plain file (kept as the release `manual` by [`switch`]).
    File,
    /// No agent was installed.
    None,
}

/// The answer of [`connect`]: the previous agent and whether a unit was installed.
pub fn parse_connect(output: &str, robot: &RobotEntry) -> Result<(Previous, bool), String> {
    let mut previous = None;
    let mut unit = None;
    for line in output.lines().map(str::trim) {
        if let Some(target) = line.strip_prefix("previous link ") {
            previous = Some(Previous::Link(target.to_owned()));
        } else if line == "previous file" {
            previous = Some(Previous::File);
        } else if line == "previous none" {
            previous = Some(Previous::None);
        } else if line == "unit present" {
            unit = Some(true);
        } else if line == "unit absent" {
            unit = Some(false);
        }
    }
    match (previous, unit) {
        (Some(Previous::File), Some(unit)) => Ok((
            Previous::Link(format!("{}/agent", release_dir(robot, "manual"))),
            unit,
        )),
        (Some(previous), Some(unit)) => Ok((previous, unit)),
        _ => Err(format!("unexpected answer from the robot: {:?}", output.trim())),
    }
}

/// `rollback`: the previous link (or none), the previous unit (or none), reload, and, when the service
/// was restarted (`restarted`), the previous agent restarted (or the service stopped when there was
/// none). Before the restart the previous agent still runs, untouched.
pub fn rollback(robot: &RobotEntry, previous: &Previous, had_unit: bool, restarted: bool) -> String {
    let link = quote(&agent_link(robot));
    let next = quote(&format!("{}.next", agent_link(robot)));
    let unit = quote(&unit_path(robot));
    let sudo = sudo(robot);
    let restore_link = match previous {
        Previous::Link(target) => format!("ln -sfn {} {next}; mv -Tf {next} {link}", quote(target)),
        Previous::File => format!(
            "ln -sfn {} {next}; mv -Tf {next} {link}",
            quote(&format!("{}/agent", release_dir(robot, "manual")))
        ),
        Previous::None => format!("rm -f {link}"),
    };
    let restore_unit = if had_unit {
        format!("{sudo}install -m 0644 {} {unit}", quote(&backup_path(robot)))
    } else {
        format!("{sudo}rm -f {unit}")
    };
    let service = if !restarted {
        "true".to_owned()
    } else if matches!(previous, Previous::None) {
        format!("{sudo}systemctl stop {UNIT_NAME} || true")
    } else {
        format!("{sudo}systemctl restart {UNIT_NAME}")
    };
    format!("set -e; {restore_link}; {restore_unit}; {sudo}systemctl daemon-reload; {service}")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fleet::Inventory;
    use std::path::Path;

    fn robot() -> RobotEntry {
        Inventory::parse(
            "[[robot]]\nname = \"a\"\nhost = \"h\"\nsudo = true\n",
            Path::new("robots.toml"),
        )
        .unwrap()
        .robots
        .remove(0)
    }

    #[test]
    fn the_switch_is_one_rename_of_a_new_link() {
        let script = switch(&robot(), "0123456789ab");
        assert!(
            script.ends_with(
                "ln -sfn /home/nao/agent/releases/0123456789ab/agent /home/nao/bin/agent.next; \
                 mv -Tf /home/nao/bin/agent.next /home/nao/bin/agent"
            ),
            "{script}"
        );
    }

    #[test]
    fn the_connect_answer_names_what_to_roll_back_to() {
        let robot = robot();
        assert_eq!(
            parse_connect(
                "previous link /home/nao/agent/releases/aa/agent\nunit present\n",
                &robot
            ),
            Ok((Previous::Link("/home/nao/agent/releases/aa/agent".into()), true))
        );
        assert_eq!(
            parse_connect("previous file\nunit absent\n", &robot),
            Ok((
                Previous::Link("/home/nao/agent/releases/manual/agent".into()),
                false
            ))
        );
        assert!(parse_connect("Welcome to the NAO\n", &robot).is_err());
    }

    #[test]
    fn a_roll_back_restores_link_unit_and_service() {
        let robot = robot();
        let script = rollback(
            &robot,
            &Previous::Link("/home/nao/agent/releases/aa/agent".into()),
            true,
            true,
        );
        assert!(script.contains("ln -sfn /home/nao/agent/releases/aa/agent /home/nao/bin/agent.next"));
        assert!(script.contains("sudo -n install -m 0644 /home/nao/agent/previous.service"));
        assert!(
            script.ends_with("sudo -n systemctl restart nao-agent.service"),
            "{script}"
        );
        let none = rollback(&robot, &Previous::None, false, true);
        let early = rollback(&robot, &Previous::None, false, false);
        assert!(
            early.ends_with("daemon-reload; true") && !early.contains("restart"),
            "{early}"
        );
        assert!(
            none.contains("rm -f /home/nao/bin/agent;") && none.contains("systemctl stop"),
            "{none}"
        );
    }
}
