//! `station discover` on loopback: two real agents send their signed beacons to the station's port, one
//! paired and one not, and a third sender forges a beacon under the paired agent's fingerprint (its
//! certificate, another key's signature). The station lists both agents with their fingerprints and
//! says which it pins, and refuses the forgery instead of listing it.

mod link_support;

use std::net::UdpSocket;
use std::process::Command;

use link::{Beacon, Identity, Role, TrustStore};

#[test]
fn the_station_lists_paired_and_unpaired_agents_and_refuses_a_forged_beacon() {
    let directory = link_support::scratch_directory("fleet-discover");
    let station_dir = directory.join("station");
    let station = Identity::load_or_generate(&station_dir, Role::Station).expect("station key");
    let paired_dir = directory.join("paired");
    let paired = Identity::load_or_generate(&paired_dir, Role::Agent).expect("agent key");
    let stranger_dir = directory.join("stranger");
    let stranger = Identity::load_or_generate(&stranger_dir, Role::Agent).expect("agent key");
    TrustStore::with([paired.fingerprint()])
        .save(&station_dir, Role::Agent)
        .expect("the station pins one agent");
    for agent_dir in [&paired_dir, &stranger_dir] {
        TrustStore::with([station.fingerprint()])
            .save(agent_dir, Role::Station)
            .expect("trust");
    }
    // The station's port: taken and released, then given to both sides.
    let port = UdpSocket::bind("127.0.0.1:0")
        .and_then(|socket| socket.local_addr())
        .expect("port")
        .port();
    let beacon = format!("127.0.0.1:{port}");
    let _paired_agent = link_support::spawn_agent(
        &["--body", "stand-in", "--beacon", &beacon, "--name", "nao-paired"],
        &paired_dir,
    );
    let _stranger_agent = link_support::spawn_agent(
        &[
            "--body",
            "stand-in",
            "--beacon",
            &beacon,
            "--name",
            "nao-stranger",
        ],
        &stranger_dir,
    );
    // The forger: the paired agent's certificate with the stranger's signature, sent every 200 ms.
    let genuine = Beacon {
        name: "nao-paired".into(),
        link_port: 1,
        software: "agent forged".into(),
        sequence: 1_000,
        sent_unix_ms: 0,
    };
    let real = genuine.sign(&paired).expect("sign");
    let other = genuine.sign(&stranger).expect("sign");
    let cert_len = |bytes: &[u8]| usize::from(u16::from_le_bytes([bytes[5], bytes[6]]));
    let mut forged = real[..7 + cert_len(&real)].to_vec();
    forged.extend_from_slice(&other[7 + cert_len(&other)..]);
    let forger = std::thread::spawn(move || {
        let socket = UdpSocket::bind("127.0.0.1:0").expect("forger socket");
        for _ in 0..10 {
            let _ = socket.send_to(&forged, ("127.0.0.1", port));
            std::thread::sleep(std::time::Duration::from_millis(200));
        }
    });
    let output = Command::new(tests::binary("station").expect("station binary"))
        .args([
            "discover",
            "--listen",
            &beacon,
            "--seconds",
            "2.5",
            "--config-dir",
        ])
        .arg(&station_dir)
        .output()
        .expect("station discover runs");
    let _ = forger.join();
    let text = String::from_utf8_lossy(&output.stdout).into_owned();
    assert!(
        output.status.success(),
        "{text}{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let line = |name: &str| {
        text.lines()
            .find(|line| line.starts_with(name))
            .unwrap_or_else(|| panic!("{name} is listed: {text}"))
            .to_owned()
    };
    let paired_line = line("nao-paired ");
    assert!(
        paired_line.contains(&paired.fingerprint().to_string()),
        "{paired_line}"
    );
    assert!(
        paired_line.split_whitespace().nth(2) == Some("yes"),
        "paired: {paired_line}"
    );
    assert!(
        !paired_line.contains("forged"),
        "the forgery did not replace the agent: {paired_line}"
    );
    let stranger_line = line("nao-stranger ");
    assert!(
        stranger_line.contains(&stranger.fingerprint().to_string()),
        "{stranger_line}"
    );
    assert!(
        stranger_line.split_whitespace().nth(2) == Some("NO"),
        "unpaired: {stranger_line}"
    );
    assert!(
        text.contains(&format!(
            "claiming {}: its signature does not verify",
            paired.fingerprint()
        )),
        "the forgery is refused and named: {text}"
    );
    assert_eq!(
        text.matches(&paired.fingerprint().to_string()).count(),
        2,
        "one row, one refusal: {text}"
    );
}
