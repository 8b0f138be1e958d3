//! `station deploy` for real: two robots, each an OpenSSH server on its own port of 127.0.0.1
//! (`fleet_support`), deployed in parallel with the real `agent` binary; then a build that installs but
//! never answers is deployed to one of them, fails at the check, and is rolled back, leaving the previous
//! agent running and answering. Last, `station logs fetch` copies robot-b's agent log from the same
//! server.

mod fleet_support;
mod link_support;

use std::os::unix::fs::PermissionsExt;
use std::process::Command;
use std::time::Duration;

use fleet_support::{SshClient, SshRobot};
use link::{Identity, Role, TrustFile};

fn station(arguments: &[&str]) -> (bool, String) {
    let output = Command::new(tests::binary("station").expect("station binary"))
        .args(arguments)
        .output()
        .expect("station runs");
    (
        output.status.success(),
        format!(
            "{}{}",
            String::from_utf8_lossy(&output.stdout),
            String::from_utf8_lossy(&output.stderr)
        ),
    )
}

#[test]
fn deploy_two_robots_then_roll_back_a_build_that_does_not_answer() {
    let directory = link_support::scratch_directory("fleet-deploy");
    let client = SshClient::new(&directory);
    let robots = [
        SshRobot::start(&client, "robot-a"),
        SshRobot::start(&client, "robot-b"),
    ];
    let inventory = directory.join("robots.toml");
    std::fs::write(
        &inventory,
        robots
            .iter()
            .map(|robot| robot.inventory_entry(&client.user))
            .collect::<Vec<_>>()
            .join("\n"),
    )
    .expect("inventory");
    let config = directory.join("station");
    let agent = tests::binary("agent").expect("agent binary");
    let agent_text = agent.display().to_string();
    let common = [
        "--inventory",
        inventory.to_str().expect("path"),
        "--config-dir",
        config.to_str().expect("path"),
        "--ssh-config",
        client.config.to_str().expect("path"),
    ];

    // The dry run names every step and runs nothing.
    let mut dry = vec!["deploy", "--binary", &agent_text, "--dry-run"];
    dry.extend(common);
    let (ok, out) = station(&dry);
    assert!(ok, "{out}");
    for step in [
        "connect:", "copy:", "trust:", "unit:", "switch:", "restart:", "check:",
    ] {
        assert!(out.matches(step).count() >= 2, "{step} for both robots in {out}");
    }
    assert!(
        robots.iter().all(|robot| robot.agent_pid().is_none()),
        "a dry run starts nothing"
    );

    // First deploy: both robots, in parallel, pairing the new agents.
    let mut first = vec!["deploy", "--binary", &agent_text, "--pair"];
    first.extend(common);
    let (ok, out) = station(&first);
    assert!(
        ok,
        "the first deploy succeeds: {out}\n{}\n{}",
        robots[0].sshd_log(),
        robots[0].agent_log()
    );
    assert!(
        out.contains("deployed agent ") && out.contains("to 2 of 2 robots"),
        "{out}"
    );
    let station_identity = Identity::load_or_generate(&config, Role::Station).expect("station key");
    let pinned = TrustFile::open(&config, Role::Agent)
        .expect("trust")
        .fingerprints();
    assert_eq!(pinned.len(), 2, "both agents are pinned: {out}");
    let mut first_pid = Vec::new();
    for robot in &robots {
        let pid = robot
            .agent_pid()
            .unwrap_or_else(|| panic!("{} runs its agent: {out}", robot.name));
        first_pid.push(pid);
        let link = std::fs::read_link(robot.home.join("bin/agent")).expect("bin/agent is a link");
        assert!(
            link.starts_with(robot.home.join("agent/releases")),
            "{}",
            link.display()
        );
        let exe = std::fs::read_link(format!("/proc/{pid}/exe")).expect("exe");
        assert_eq!(exe, link, "{}'s service runs the release", robot.name);
        let unit = std::fs::read_to_string(robot.unit_dir.join("nao-agent.service")).expect("unit");
        assert!(
            unit.contains(&format!("--listen 127.0.0.1:{}", robot.agent_port)),
            "{unit}"
        );
        let trusted = std::fs::read_to_string(robot.home.join(".config/nao-agent/trusted-stations.txt"))
            .expect("the robot's trust list");
        assert!(
            trusted.contains(&station_identity.fingerprint().to_string()),
            "{trusted}"
        );
    }
    let release_a = std::fs::read_link(robots[1].home.join("bin/agent")).expect("link");

    // A build that installs but never answers (as a service it only sleeps; --version, --trust and
    // --print-fingerprint are the real agent's), deployed to robot-b alone.
    let broken = directory.join("broken-agent");
    std::fs::write(
        &broken,
        format!(
            "#!/bin/sh\n# An agent build that never answers on the link.\nfor argument; do\n  \
             [ \"$argument\" = --body ] && exec sleep 600\ndone\nexec {agent_text} \"$@\"\n"
        ),
    )
    .expect("broken build");
    std::fs::set_permissions(&broken, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    let broken_text = broken.display().to_string();
    let mut second = vec![
        "deploy",
        "robot-b",
        "--binary",
        &broken_text,
        "--check-timeout",
        "3",
    ];
    second.extend(common);
    let (ok, out) = station(&second);
    assert!(!ok, "the broken deploy fails: {out}");
    assert!(
        out.contains("robot-b: failed at check"),
        "the summary names robot and step: {out}"
    );
    assert!(out.contains("previous agent restored and answering"), "{out}");
    assert!(out.contains("to 0 of 1 robots"), "{out}");

    // The previous agent runs again, from the previous release, and answers a station of its own.
    assert_eq!(
        std::fs::read_link(robots[1].home.join("bin/agent")).expect("link"),
        release_a,
        "bin/agent points at the previous release again"
    );
    let pid = robots[1]
        .agent_pid()
        .expect("robot-b runs an agent after the roll-back");
    assert_ne!(pid, first_pid[1], "it was restarted");
    assert_eq!(
        std::fs::read_link(format!("/proc/{pid}/exe")).expect("exe"),
        release_a
    );
    let agent_fp = pinned.iter().copied().find(|fp| {
        link_support::connect(
            std::net::SocketAddr::from(([127, 0, 0, 1], robots[1].agent_port)),
            &station_identity,
            *fp,
            false,
        )
        .wait_for_handshake(Duration::from_secs(5))
            != link::ControlState::NotConnected
    });
    assert!(agent_fp.is_some(), "the rolled-back agent answers on the link");
    // robot-a was not touched by the second deploy.
    assert_eq!(robots[0].agent_pid(), Some(first_pid[0]));
    let calls = robots[1].systemctl_log();
    assert_eq!(
        calls.matches("restart nao-agent.service").count(),
        3,
        "deploy, broken deploy, roll-back: {calls}"
    );

    // `station logs fetch`: the agent's own log (here the stand-in's capture of its stderr) comes home.
    let into = directory.join("fetched");
    let into_text = into.display().to_string();
    let mut fetch = vec!["logs", "fetch", "robot-b", "--into", &into_text];
    fetch.extend(common);
    let (ok, out) = station(&fetch);
    assert!(ok, "logs fetch succeeds: {out}");
    let fetched: Vec<_> = std::fs::read_dir(&into)
        .expect("fetched directory")
        .flatten()
        .collect();
    assert_eq!(fetched.len(), 1, "one directory for the one robot: {out}");
    let name = fetched[0].file_name().to_string_lossy().into_owned();
    assert!(name.starts_with("robot-b-"), "named after the robot: {name}");
    let log = std::fs::read_to_string(fetched[0].path().join("logs/nao-agent.service.log"))
        .unwrap_or_else(|error| panic!("the agent's log was fetched ({error}): {out}"));
    assert!(log.contains("agent: listening on 127.0.0.1:"), "{log}");
    assert!(out.contains("robot-b: ") && out.contains("logs/ ("), "{out}");
}
