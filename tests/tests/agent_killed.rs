//! `kill -9` of the agent under a live operator session, all real processes on real sockets: the `agent`
//! binary (stand-in body) on 127.0.0.1, the `station` binary in tmux connected to it with `--robot` and
//! recording with `--record`. After SIGKILL the UI must show "LINK LOST" within about a second, the
//! recording must go on (messages keep arriving after the kill), and quitting must leave a finished,
//! readable file, whose `/link/statistics` shows the link up with a round trip, then lost.

use std::net::UdpSocket;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, SystemTime, UNIX_EPOCH};

use logs::LogIndex;
use tests::tmux::{Tmux, shell_quote, wait_for_file};

struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

struct KillOnDrop(Child);

impl Drop for KillOnDrop {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

fn output_of(program: &Path, arguments: &[&str], environment: &[(&str, &Path)]) -> String {
    let mut command = Command::new(program);
    command.args(arguments);
    for (name, value) in environment {
        command.env(name, value);
    }
    let output = command.output().expect("run");
    assert!(output.status.success(), "{program:?} {arguments:?}: {output:?}");
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn free_udp_port() -> u16 {
    let socket = UdpSocket::bind("127.0.0.1:0").expect("bind");
    socket.local_addr().expect("address").port()
}

fn unix_ns_now() -> u64 {
    let since = SystemTime::now().duration_since(UNIX_EPOCH).expect("clock");
    u64::try_from(since.as_nanos()).expect("fits")
}

#[test]
fn killing_the_agent_shows_link_lost_and_the_recording_goes_on() {
    let station = tests::binary("station").unwrap();
    let agent = tests::binary("agent").unwrap();
    let scratch = Scratch(std::env::temp_dir().join(format!("agent-killed-{}", std::process::id())));
    let _ = std::fs::remove_dir_all(&scratch.0);
    let agent_config = scratch.0.join("agent");
    let station_config = scratch.0.join("station");
    for directory in [&agent_config, &station_config, &scratch.0.join("data")] {
        std::fs::create_dir_all(directory).expect("scratch directory");
    }

    // Pair the two key pairs both ways, as an operator would.
    let station_config_arg = station_config.to_string_lossy().into_owned();
    let agent_config_arg = agent_config.to_string_lossy().into_owned();
    let printed = output_of(&station, &["pair", "--config-dir", &station_config_arg], &[]);
    let station_fingerprint = printed
        .split_whitespace()
        .find(|word| word.len() == 64)
        .expect("station fingerprint")
        .to_owned();
    let agent_fingerprint = output_of(
        &agent,
        &[
            "--body",
            "stand-in",
            "--print-fingerprint",
            "--config-dir",
            &agent_config_arg,
        ],
        &[],
    )
    .trim()
    .to_owned();
    output_of(
        &station,
        &[
            "pair",
            "--config-dir",
            &station_config_arg,
            "--accept",
            &agent_fingerprint,
        ],
        &[],
    );

    let port = free_udp_port();
    let listen = format!("127.0.0.1:{port}");
    let mut agent_process = KillOnDrop(
        Command::new(&agent)
            .args([
                "--body",
                "stand-in",
                "--listen",
                &listen,
                "--config-dir",
                &agent_config_arg,
            ])
            .args(["--trust", &station_fingerprint])
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("start agent"),
    );

    let recording = scratch.0.join("session.mcap");
    let status_file = scratch.0.join("exit-status");
    // The station's config directory is `$XDG_CONFIG_HOME/nao-station`, where `pair` put the keys.
    let xdg_config = scratch.0.join("xdg-config");
    std::fs::create_dir_all(&xdg_config).expect("xdg config");
    std::os::unix::fs::symlink(&station_config, xdg_config.join("nao-station")).expect("link config");
    let command = format!(
        "env HOME={home} XDG_CONFIG_HOME={config} XDG_DATA_HOME={data} {station} --robot {listen} \
         --record {recording}; echo \"exit=$?\" > {status}",
        home = shell_quote(&scratch.0),
        config = shell_quote(&xdg_config),
        data = shell_quote(&scratch.0.join("data")),
        station = shell_quote(&station),
        recording = shell_quote(&recording),
        status = shell_quote(&status_file),
    );
    let tmux = Tmux::start("nao-agent-killed", 120, 40, &command).expect("tmux session");
    let (linked, _, screen) = tmux.wait_for(Duration::from_secs(30), |screen| screen.contains("LINK OK"));
    assert!(linked, "the link did not come up within 30 s:\n{screen}");
    let (identified, _, screen) = tmux.wait_for(Duration::from_secs(5), |screen| screen.contains("STAND-IN"));
    assert!(identified, "the stand-in body's ID is not shown:\n{screen}");

    // Past the first periodic link record, so one "up" record carries a round trip.
    std::thread::sleep(Duration::from_millis(1_200));
    let size_before_kill = std::fs::metadata(&recording).map(|meta| meta.len()).unwrap_or(0);
    let killed_at = unix_ns_now();
    agent_process.0.kill().expect("SIGKILL the agent");
    agent_process.0.wait().expect("reap agent");

    let (lost, after, screen) = tmux.wait_for(Duration::from_secs(5), |screen| screen.contains("LINK LOST"));
    assert!(lost, "no LINK LOST within 5 s of killing the agent:\n{screen}");
    eprintln!(
        "LINK LOST shown {:.3} s after SIGKILL of the agent",
        after.as_secs_f64()
    );
    assert!(after < Duration::from_millis(1500), "LINK LOST after {after:?}");

    // Two more seconds without an agent: the recording must keep growing.
    std::thread::sleep(Duration::from_secs(2));
    let size_after = std::fs::metadata(&recording).map(|meta| meta.len()).unwrap_or(0);
    assert!(
        size_after > size_before_kill,
        "the recording stopped growing: {size_before_kill} → {size_after} bytes"
    );

    tmux.keys(&["q"]).expect("quit");
    let (asked, _, _) = tmux.wait_for(Duration::from_secs(3), |screen| screen.contains("Quit anyway?"));
    if asked {
        tmux.keys(&["y"]).expect("confirm quit");
    }
    let status = wait_for_file(&status_file, Duration::from_secs(15));
    assert_eq!(status.trim(), "exit=0", "screen:\n{}", tmux.screen());

    assert!(logs::is_finished(&recording), "the recording was not finished");
    let mut index = LogIndex::open(&recording).expect("open the recording");
    let last_input = index
        .topic_between("/station/inputs", killed_at, index.end_unix_ns() + 1)
        .unwrap_or_default();
    let span = last_input
        .last()
        .map(|message| message.log_time_unix_ns.saturating_sub(killed_at))
        .unwrap_or(0);
    assert!(
        span > 2_000_000_000,
        "station inputs were recorded for only {:.2} s after the kill",
        span as f64 / 1e9
    );

    // The link's health was recorded once a second: up with a round trip before the kill, lost after it.
    let link_records: Vec<serde_json::Value> = index
        .topic_between("/link/statistics", 0, index.end_unix_ns() + 1)
        .unwrap_or_default()
        .iter()
        .map(|message| {
            message
                .decode::<serde_json::Value>()
                .expect("link statistics json")
        })
        .collect();
    let states: Vec<&str> = link_records
        .iter()
        .filter_map(|record| record["state"].as_str())
        .collect();
    assert!(
        states.contains(&"up") && states.last() == Some(&"lost"),
        "{states:?}"
    );
    assert!(
        link_records
            .iter()
            .any(|record| record["round_trip_ms"]["p99"].as_f64().is_some()),
        "no round trip recorded: {link_records:?}"
    );
    // No pad on a test machine: the pad topic still says so about once a second.
    let pad_records = index
        .topic_between("/pad/samples", 0, index.end_unix_ns() + 1)
        .unwrap_or_default();
    assert!(!pad_records.is_empty(), "no /pad/samples recorded");
    let first: serde_json::Value = pad_records[0].decode().expect("pad sample json");
    assert_eq!(first["connected"], serde_json::Value::Bool(false), "{first}");
    // What the operator was shown is in the log too (`foxglove.Log` on `/events`), the loss of the link
    // after the kill among it.
    let shown: Vec<String> = index
        .topic_between("/events", killed_at, index.end_unix_ns() + 1)
        .unwrap_or_default()
        .iter()
        .filter_map(|message| message.decode::<serde_json::Value>().ok())
        .filter_map(|event| event["message"].as_str().map(str::to_owned))
        .collect();
    assert!(shown.iter().any(|text| text == "link lost"), "{shown:?}");
    // And a second implementation reads it and validates every message against its schema.
    let (ok, text) = tests::python_mcap_check(&[&recording]);
    assert!(ok, "{text}");
}
