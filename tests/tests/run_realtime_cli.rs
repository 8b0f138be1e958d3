//! `station run --realtime` from the command line: a short wall-clock walk prints one JSON object with the
//! documented fields, and a lockstep-only option is refused by name with exit status 2 (a bad argument).

use std::process::Command;

#[test]
fn realtime_run_prints_its_summary_and_refuses_lockstep_options() {
    let station = tests::binary("station").expect("station binary");
    let output = Command::new(&station)
        .args([
            "run",
            "--realtime",
            "--duration",
            "2",
            "--seed",
            "2",
            "--no-record",
            "--json",
        ])
        .output()
        .expect("run station");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(output.status.success(), "{stderr}");
    let summary: serde_json::Value = serde_json::from_slice(&output.stdout).expect("one JSON object");
    assert_eq!(summary["realtime"], serde_json::Value::Bool(true), "{summary}");
    assert!(
        summary["duration_s"]
            .as_f64()
            .is_some_and(|seconds| seconds >= 2.0),
        "{summary}"
    );
    assert!(
        summary["distance_m"].as_f64().is_some_and(|metres| metres > 0.0),
        "{summary}"
    );
    assert!(
        summary["agent_cycles"]
            .as_u64()
            .is_some_and(|cycles| cycles > 100),
        "{summary}"
    );
    assert!(summary["log"].is_null(), "{summary}");

    let refused = Command::new(&station)
        .args(["run", "--realtime", "--model", "m.json", "--duration", "2"])
        .output()
        .expect("run station");
    assert_eq!(refused.status.code(), Some(2));
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(message.contains("--model is a lockstep option"), "{message}");
}
