//! The robot inventory: one `[[robot]]` table per robot in `robots.toml` (the station's config directory,
//! `~/.config/nao-station/robots.toml` on Linux, or `--inventory FILE`). docs/fleet.md describes every
//! field. Each value that ends up in a remote shell command (paths, the user, the agent's arguments) is
//! checked here against a small character set, so no quoting mistake can turn an inventory line into a
//! command on the robot; names become file names (each robot's recording is named after it).

use std::collections::BTreeSet;
use std::net::{SocketAddr, ToSocketAddrs};
use std::path::{Path, PathBuf};

use link::Fingerprint;
use serde::Deserialize;

/// The inventory's file name in the station's configuration directory.
pub const INVENTORY_FILE_NAME: &str = "robots.toml";

/// Why an inventory could not be used; each names the file and, where there is one, the robot and field.
#[derive(Debug, thiserror::Error)]
pub enum InventoryError {
    /// The file could not be read.
    #[error("{path}: {error}")]
    Read {
        /// The inventory file.
        path: PathBuf,
        /// The I/O error.
        error: std::io::Error,
    },
    /// The file is not valid TOML or has an unknown field.
    #[error("{path}: {message}")]
    Parse {
        /// The inventory file.
        path: PathBuf,
        /// What the TOML reader said.
        message: String,
    },
    /// A field's value is refused.
    #[error("{path}: robot {robot:?}, field {field} = {value:?}: {reason}")]
    Field {
        /// The inventory file.
        path: PathBuf,
        /// The robot's name (or its position when the name is the problem).
        robot: String,
        /// The field.
        field: &'static str,
        /// The refused value.
        value: String,
        /// Why.
        reason: String,
    },
    /// A robot asked for on the command line is not in the inventory.
    #[error("{path}: no robot named {name:?} (the inventory has: {known})")]
    Unknown {
        /// The inventory file.
        path: PathBuf,
        /// The name asked for.
        name: String,
        /// The names it has, comma separated.
        known: String,
    },
}

/// One `[[robot]]` table as written.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
struct RobotTable {
    name: String,
    host: String,
    ssh_host: Option<String>,
    ssh_port: Option<u16>,
    user: Option<String>,
    group: Option<String>,
    home: Option<String>,
    unit_dir: Option<String>,
    sudo: Option<bool>,
    agent_port: Option<u16>,
    listen: Option<String>,
    body_args: Option<String>,
    fingerprint: Option<String>,
    log_dir: Option<String>,
    imu_calibration: Option<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct InventoryTable {
    #[serde(default)]
    robot: Vec<RobotTable>,
}

/// One robot of the team, checked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RobotEntry {
    /// Its name: letters, digits, `-` and `_` (it names its recording and its fetched logs).
    pub name: String,
    /// The address of its agent (a name or an IP address).
    pub host: String,
    /// What `ssh` is given as the destination: `ssh_host` if set (an alias of `~/.ssh/config`), else
    /// `user@host`.
    pub ssh_destination: String,
    /// `ssh -p` (none: ssh's own default or its config).
    pub ssh_port: Option<u16>,
    /// The robot's user that runs the agent (`nao`).
    pub user: String,
    /// That user's group (`nao`).
    pub group: String,
    /// That user's home on the robot (`/home/nao`): the agent is installed under it.
    pub home: String,
    /// Where the systemd unit goes (`/etc/systemd/system`).
    pub unit_dir: String,
    /// Whether installing the unit and `systemctl` need `sudo -n` (the robot's user is not root).
    pub sudo: bool,
    /// The agent's UDP port (47800).
    pub agent_port: u16,
    /// The address the agent listens on (`0.0.0.0`).
    pub listen: String,
    /// The agent's body arguments in its unit (`--body lola --lola-socket /tmp/robocup`).
    pub body_args: Vec<String>,
    /// The agent's fingerprint, if the inventory pins it (a deploy then refuses a robot whose key changed).
    pub fingerprint: Option<Fingerprint>,
    /// A directory of log files on the robot that `station logs fetch` copies too (none by default:
    /// the agent logs to the journal).
    pub log_dir: Option<String>,
    /// This robot's IMU calibration file on this station (`station calibrate-imu`), relative to the
    /// inventory's directory unless absolute; `None` recognises its raw IMU.
    pub imu_calibration: Option<std::path::PathBuf>,
}

impl RobotEntry {
    /// Where the agent keeps its key and trusted stations on the robot.
    pub fn agent_config_dir(&self) -> String {
        format!("{}/.config/nao-agent", self.home)
    }

    /// The agent's address for the link, resolved now.
    pub fn agent_address(&self) -> Result<SocketAddr, String> {
        (self.host.as_str(), self.agent_port)
            .to_socket_addrs()
            .map_err(|error| format!("robot {}: cannot resolve {}: {error}", self.name, self.host))?
            .next()
            .ok_or_else(|| format!("robot {}: {} has no address", self.name, self.host))
    }
}

/// The team: every robot of the inventory, in the file's order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Inventory {
    /// The file it was read from.
    pub path: PathBuf,
    /// The robots.
    pub robots: Vec<RobotEntry>,
}

/// Characters allowed in a value that goes into a remote shell command unquoted-safe.
fn shell_safe(text: &str, extra: &str) -> bool {
    !text.is_empty()
        && text
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "._-/".contains(c) || extra.contains(c))
}

impl Inventory {
    /// The default inventory path in `config_dir`.
    pub fn default_path(config_dir: &Path) -> PathBuf {
        config_dir.join(INVENTORY_FILE_NAME)
    }

    /// Read and check `path`.
    pub fn load(path: &Path) -> Result<Self, InventoryError> {
        let text = std::fs::read_to_string(path).map_err(|error| InventoryError::Read {
            path: path.to_owned(),
            error,
        })?;
        Self::parse(&text, path)
    }

    /// Check inventory `text` (read from `path`, which only names it in errors).
    pub fn parse(text: &str, path: &Path) -> Result<Self, InventoryError> {
        let table: InventoryTable = toml::from_str(text).map_err(|error| InventoryError::Parse {
            path: path.to_owned(),
            message: error.message().to_owned(),
        })?;
        let mut names = BTreeSet::new();
        let mut robots = Vec::with_capacity(table.robot.len());
        for (index, robot) in table.robot.into_iter().enumerate() {
            let entry = check_robot(robot, index, path)?;
            if !names.insert(entry.name.clone()) {
                return Err(InventoryError::Field {
                    path: path.to_owned(),
                    robot: entry.name.clone(),
                    field: "name",
                    value: entry.name,
                    reason: "two robots have this name".to_owned(),
                });
            }
            robots.push(entry);
        }
        Ok(Inventory {
            path: path.to_owned(),
            robots,
        })
    }

    /// The robots named, in the order given; all of them when `names` is empty.
    pub fn select(&self, names: &[String]) -> Result<Vec<RobotEntry>, InventoryError> {
        if names.is_empty() {
            return Ok(self.robots.clone());
        }
        names
            .iter()
            .map(|name| {
                self.robots
                    .iter()
                    .find(|robot| &robot.name == name)
                    .cloned()
                    .ok_or_else(|| InventoryError::Unknown {
                        path: self.path.clone(),
                        name: name.clone(),
                        known: self
                            .robots
                            .iter()
                            .map(|robot| robot.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", "),
                    })
            })
            .collect()
    }
}

fn check_robot(robot: RobotTable, index: usize, path: &Path) -> Result<RobotEntry, InventoryError> {
    let label = if robot.name.is_empty() {
        format!("#{}", index + 1)
    } else {
        robot.name.clone()
    };
    let refuse = |field: &'static str, value: &str, reason: &str| InventoryError::Field {
        path: path.to_owned(),
        robot: label.clone(),
        field,
        value: value.to_owned(),
        reason: reason.to_owned(),
    };
    let name_ok = !robot.name.is_empty()
        && robot.name.len() <= 64
        && robot
            .name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if !name_ok {
        return Err(refuse(
            "name",
            &robot.name,
            "use 1 to 64 letters, digits, - or _ (it names the robot's files)",
        ));
    }
    if !shell_safe(&robot.host, ":") {
        return Err(refuse("host", &robot.host, "expected a host name or IP address"));
    }
    let user = robot.user.unwrap_or_else(|| "nao".to_owned());
    if !shell_safe(&user, "") || user.contains('/') {
        return Err(refuse("user", &user, "expected a user name"));
    }
    let group = robot.group.unwrap_or_else(|| user.clone());
    if !shell_safe(&group, "") || group.contains('/') {
        return Err(refuse("group", &group, "expected a group name"));
    }
    let ssh_destination = match robot.ssh_host {
        Some(alias) => {
            if !shell_safe(&alias, "@:") {
                return Err(refuse("ssh_host", &alias, "expected an ssh host or alias"));
            }
            alias
        }
        None => format!("{user}@{}", robot.host),
    };
    let home = robot.home.unwrap_or_else(|| format!("/home/{user}"));
    let unit_dir = robot.unit_dir.unwrap_or_else(|| "/etc/systemd/system".to_owned());
    let log_dir = robot.log_dir;
    let mut paths = vec![("home", &home), ("unit_dir", &unit_dir)];
    if let Some(log_dir) = &log_dir {
        paths.push(("log_dir", log_dir));
    }
    for (field, value) in paths {
        if !value.starts_with('/') || !shell_safe(value, "") || value.contains("..") {
            return Err(refuse(
                field,
                value,
                "expected an absolute path of letters, digits, ., _, - and /",
            ));
        }
    }
    let listen = robot.listen.unwrap_or_else(|| "0.0.0.0".to_owned());
    if listen.parse::<std::net::IpAddr>().is_err() {
        return Err(refuse(
            "listen",
            &listen,
            "expected an IP address such as 0.0.0.0",
        ));
    }
    let body_text = robot
        .body_args
        .unwrap_or_else(|| "--body lola --lola-socket /tmp/robocup".to_owned());
    let body_args: Vec<String> = body_text.split_whitespace().map(str::to_owned).collect();
    if body_args.is_empty() || !body_args.iter().all(|word| shell_safe(word, "=:,")) {
        return Err(refuse(
            "body_args",
            &body_text,
            "expected agent options of letters, digits and . _ - / = : , separated by spaces",
        ));
    }
    let fingerprint = match robot.fingerprint {
        Some(text) => Some(text.parse::<Fingerprint>().map_err(|_| {
            refuse(
                "fingerprint",
                &text,
                "expected 64 hex digits, as `agent --print-fingerprint` prints",
            )
        })?),
        None => None,
    };
    // A calibration file is read when the robot is operated, so a broken one stops only that.
    let imu_calibration = robot.imu_calibration.map(|file| {
        let file = std::path::PathBuf::from(file);
        match path.parent() {
            Some(directory) if file.is_relative() => directory.join(file),
            _ => file,
        }
    });
    Ok(RobotEntry {
        name: robot.name,
        host: robot.host,
        ssh_destination,
        ssh_port: robot.ssh_port,
        user,
        group,
        home,
        unit_dir,
        sudo: robot.sudo.unwrap_or(false),
        agent_port: robot.agent_port.unwrap_or(link::DEFAULT_PORT),
        listen,
        body_args,
        fingerprint,
        log_dir,
        imu_calibration,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Inventory, InventoryError> {
        Inventory::parse(text, Path::new("/cfg/robots.toml"))
    }

    #[test]
    fn defaults_follow_the_nao_image() {
        let inventory = parse("[[robot]]\nname = \"nao-21\"\nhost = \"10.0.21.1\"\n").unwrap();
        let robot = &inventory.robots[0];
        assert_eq!(robot.ssh_destination, "nao@10.0.21.1");
        assert_eq!(robot.home, "/home/nao");
        assert_eq!(robot.unit_dir, "/etc/systemd/system");
        assert_eq!(robot.agent_port, 47800);
        assert_eq!(
            robot.body_args,
            ["--body", "lola", "--lola-socket", "/tmp/robocup"]
        );
        assert_eq!(robot.agent_config_dir(), "/home/nao/.config/nao-agent");
        assert_eq!(robot.imu_calibration, None);
    }

    #[test]
    fn a_robots_imu_calibration_is_found_beside_the_inventory_unless_absolute() {
        let inventory = parse(
            "[[robot]]\nname = \"a\"\nhost = \"h\"\nimu_calibration = \"imu/a.json\"\n\
             [[robot]]\nname = \"b\"\nhost = \"i\"\nimu_calibration = \"/lab/b.json\"\n",
        )
        .unwrap();
        assert_eq!(
            inventory.robots[0].imu_calibration.as_deref(),
            Some(Path::new("/cfg/imu/a.json"))
        );
        assert_eq!(
            inventory.robots[1].imu_calibration.as_deref(),
            Some(Path::new("/lab/b.json"))
        );
    }

    #[test]
    fn a_bad_value_is_named_with_its_robot_and_field() {
        let error = parse("[[robot]]\nname = \"a\"\nhost = \"h\"\nhome = \"/tmp/x; rm -rf /\"\n")
            .unwrap_err()
            .to_string();
        assert!(error.contains("/cfg/robots.toml"), "{error}");
        assert!(error.contains("robot \"a\", field home"), "{error}");
        let twice = parse("[[robot]]\nname = \"a\"\nhost = \"h\"\n[[robot]]\nname = \"a\"\nhost = \"g\"\n")
            .unwrap_err()
            .to_string();
        assert!(twice.contains("two robots have this name"), "{twice}");
        let unknown = parse("[[robot]]\nname = \"a\"\nhost = \"h\"\ncolour = 1\n")
            .unwrap_err()
            .to_string();
        assert!(unknown.contains("colour"), "{unknown}");
        let name = parse("[[robot]]\nname = \"a b\"\nhost = \"h\"\n")
            .unwrap_err()
            .to_string();
        assert!(name.contains("field name"), "{name}");
    }

    #[test]
    fn selecting_an_unknown_robot_lists_the_known_ones() {
        let inventory =
            parse("[[robot]]\nname = \"a\"\nhost = \"h\"\n[[robot]]\nname = \"b\"\nhost = \"g\"\n").unwrap();
        assert_eq!(inventory.select(&[]).unwrap().len(), 2);
        assert_eq!(inventory.select(&["b".into()]).unwrap()[0].host, "g");
        let error = inventory.select(&["c".into()]).unwrap_err().to_string();
        assert!(
            error.contains("no robot named \"c\"") && error.contains("a, b"),
            "{error}"
        );
    }
}
