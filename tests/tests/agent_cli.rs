//! The `agent` command line as the README writes it: `agent --print-fingerprint` works alone (no `--body`),
//! and running without a body is refused with the flag named.

use std::process::Command;

#[test]
fn print_fingerprint_needs_no_body_and_running_needs_one() {
    let directory = std::env::temp_dir().join(format!("agent-cli-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&directory);
    let agent = tests::binary("agent").expect("agent binary");
    let printed = Command::new(&agent)
        .args(["--print-fingerprint", "--config-dir"])
        .arg(&directory)
        .output()
        .expect("agent runs");
    assert!(
        printed.status.success(),
        "{}",
        String::from_utf8_lossy(&printed.stderr)
    );
    let fingerprint = String::from_utf8_lossy(&printed.stdout).trim().to_owned();
    assert_eq!(fingerprint.len(), 64, "{fingerprint}");
    assert!(
        fingerprint.chars().all(|c| c.is_ascii_hexdigit()),
        "{fingerprint}"
    );

    let refused = Command::new(&agent)
        .arg("--config-dir")
        .arg(&directory)
        .output()
        .expect("agent runs");
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--body"));
    let _ = std::fs::remove_dir_all(&directory);
}
