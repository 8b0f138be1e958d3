//! Sweeps split across processes give what one process gives: `station trial` on 4 shards with
//! `--results`, then `station merge`, prints byte for byte the report of one unsharded `trial`, as text and
//! as JSON; the same for `station collect` on 2 shards. A merge with a shard missing, or of two different
//! sweeps, is refused with the items and files named.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scratch(name: &str) -> PathBuf {
    let directory = std::env::temp_dir().join(format!("nao-shard-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    std::fs::create_dir_all(&directory).expect("scratch directory");
    directory
}

fn station(arguments: &[&str], home: &Path) -> Output {
    Command::new(tests::binary("station").expect("station binary"))
        .args(arguments)
        .env("HOME", home)
        .env("XDG_CONFIG_HOME", home.join("config"))
        .env("XDG_DATA_HOME", home.join("data"))
        .output()
        .expect("station runs")
}

fn stdout_of(arguments: &[&str], home: &Path) -> String {
    let output = station(arguments, home);
    assert!(
        output.status.success(),
        "station {arguments:?} failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("utf-8")
}

const TRIAL: [&str; 8] = [
    "trial",
    "--compare",
    "open-loop,hand-tuned",
    "--runs",
    "4",
    "--limit",
    "12",
    "--seed",
];

#[test]
fn four_trial_shards_merged_print_what_one_process_prints() {
    let home = scratch("trial-home");
    let results = scratch("trial-results");
    let mut whole: Vec<&str> = TRIAL.to_vec();
    whole.push("5");
    let text = stdout_of(&whole, &home);
    let mut whole_json = whole.clone();
    whole_json.push("--json");
    let json = stdout_of(&whole_json, &home);
    let results_arg = results.to_string_lossy().into_owned();
    for k in 1..=4 {
        let shard = format!("{k}/4");
        let mut arguments = whole.clone();
        arguments.extend(["--shard", &shard, "--results", &results_arg]);
        let said = stdout_of(&arguments, &home);
        assert!(
            said.contains(&format!("trial shard {k}/4: 2 of 8 runs written")),
            "{said}"
        );
    }
    let merged_text = stdout_of(&["merge", &results_arg], &home);
    let merged_json = stdout_of(&["merge", &results_arg, "--json"], &home);
    println!(
        "SHARD-MERGE: unsharded trial report {} bytes, merged {} bytes",
        json.len(),
        merged_json.len()
    );
    assert_eq!(
        merged_text, text,
        "the merged text report differs from one process's"
    );
    assert_eq!(
        merged_json, json,
        "the merged JSON report differs from one process's"
    );
    assert!(
        json.lines().count() == 2 && json.contains("\"paired\":[{"),
        "{json}"
    );

    // One shard's files gone: the merge names what is missing.
    for entry in std::fs::read_dir(&results).expect("results") {
        let path = entry.expect("entry").path();
        if path.to_string_lossy().ends_with("-000002.json") {
            std::fs::remove_file(&path).expect("remove");
        }
    }
    let refused = station(&["merge", &results_arg], &home);
    assert!(!refused.status.success());
    let message = String::from_utf8_lossy(&refused.stderr);
    assert!(
        message.contains("1 of 8 trial items are missing (items 2)"),
        "{message}"
    );

    // Another sweep's shard in the same directory is refused by file.
    let mut other = TRIAL.to_vec();
    other.extend(["6", "--shard", "3/4", "--results", &results_arg]);
    stdout_of(&other, &home);
    let mixed = station(&["merge", &results_arg], &home);
    let message = String::from_utf8_lossy(&mixed.stderr);
    assert!(message.contains("different sweeps"), "{message}");
    let _ = std::fs::remove_dir_all(&home);
    let _ = std::fs::remove_dir_all(&results);
}

#[test]
fn two_collect_shards_merged_print_what_one_process_prints() {
    let home = scratch("collect-home");
    let out = scratch("collect-out");
    let results = scratch("collect-results");
    let out_arg = out.to_string_lossy().into_owned();
    let results_arg = results.to_string_lossy().into_owned();
    let collect = [
        "collect",
        "--terrains",
        "flat,uphill:4",
        "--gaits",
        "flat",
        "--sets",
        "2",
        "--periods",
        "1",
        "--out",
        &out_arg,
    ];
    let whole = stdout_of(&collect, &home);
    // The shards record the same logs again (a log is never overwritten), so the first ones go.
    std::fs::remove_dir_all(&out).expect("remove the first logs");
    let mut shard_lines = Vec::new();
    for k in 1..=2 {
        let shard = format!("{k}/2");
        let mut arguments = collect.to_vec();
        arguments.extend(["--shard", &shard, "--results", &results_arg]);
        shard_lines.push(stdout_of(&arguments, &home));
    }
    let merged = stdout_of(&["merge", &results_arg], &home);
    assert_eq!(merged, whole, "shards said:\n{}", shard_lines.join("\n"));
    assert!(whole.contains(&format!("4 data sets in {out_arg};")), "{whole}");
    let _ = std::fs::remove_dir_all(&home);
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_dir_all(&results);
}
