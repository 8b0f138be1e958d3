//! The systemd unit a deploy installs: the project's `agent/deploy/nao-agent.service`, with the lines that
//! depend on the robot (`User=`, `Group=`, `ExecStart=`) written from its inventory entry. The rest (the
//! real-time limits, the restart policy, the controlled stop) is shipped as reviewed in docs/agent.md.

use crate::fleet::RobotEntry;

/// The unit's name on the robot.
pub const UNIT_NAME: &str = "nao-agent.service";

/// The shipped unit, built into the station so that a deploy from an installed station needs no checkout.
pub const SHIPPED_UNIT: &str = include_str!("../../../agent/deploy/nao-agent.service");

/// The agent's path on the robot: a symbolic link into the release directory, switched atomically.
pub fn agent_link(robot: &RobotEntry) -> String {
    format!("{}/bin/agent", robot.home)
}

/// The `ExecStart=` command for `robot`. A deployed agent announces itself under its inventory name with
/// a signed beacon to the local broadcast address, so `station discover` lists it (a failed send is logged
/// and retried, never fatal).
pub fn exec_start(robot: &RobotEntry) -> String {
    format!(
        "{} {} --listen {}:{} --config-dir {} --beacon 255.255.255.255:{} --name {}",
        agent_link(robot),
        robot.body_args.join(" "),
        robot.listen,
        robot.agent_port,
        robot.agent_config_dir(),
        link::beacon::DEFAULT_BEACON_PORT,
        robot.name
    )
}

/// `template` with the robot's user, group and command. A template without an `ExecStart=` line is
/// refused, since the unit would start nothing.
pub fn render(template: &str, robot: &RobotEntry) -> Result<String, String> {
    let mut found = false;
    let mut out = String::with_capacity(template.len() + 128);
    for line in template.lines() {
        let key = line.split('=').next().unwrap_or_default().trim();
        match key {
            "ExecStart" => {
                found = true;
                out.push_str(&format!("ExecStart={}", exec_start(robot)));
            }
            "User" => out.push_str(&format!("User={}", robot.user)),
            "Group" => out.push_str(&format!("Group={}", robot.group)),
            _ => out.push_str(line),
        }
        out.push('\n');
    }
    if found {
        Ok(out)
    } else {
        Err("the unit has no ExecStart= line".to_owned())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fleet::Inventory;
    use std::path::Path;

    #[test]
    fn the_shipped_unit_gets_the_robots_user_and_command() {
        let inventory = Inventory::parse(
            "[[robot]]\nname = \"a\"\nhost = \"h\"\nuser = \"robot\"\nhome = \"/srv/r\"\nagent_port = 47801\n",
            Path::new("robots.toml"),
        )
        .unwrap();
        let unit = render(SHIPPED_UNIT, &inventory.robots[0]).unwrap();
        assert!(
            unit.contains("\nUser=robot\n") && unit.contains("\nGroup=robot\n"),
            "{unit}"
        );
        assert!(
            unit.contains(
                "\nExecStart=/srv/r/bin/agent --body lola --lola-socket /tmp/robocup --listen 0.0.0.0:47801 \
                 --config-dir /srv/r/.config/nao-agent --beacon 255.255.255.255:47801 --name a\n"
            ),
            "{unit}"
        );
        assert!(unit.contains("LimitRTPRIO=50"), "the rest is kept");
        assert!(render("[Service]\n", &inventory.robots[0]).is_err());
    }
}
