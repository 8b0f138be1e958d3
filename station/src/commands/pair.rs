//! `station pair`: show this station's key fingerprint and accept an agent's.
//!
//! Pairing is mutual and manual: give the agent this station's fingerprint (`agent --trust FINGERPRINT`)
//! and give the station the agent's (`station pair --accept FINGERPRINT`, the agent prints it with
//! `agent --print-fingerprint`). `station pair --revoke FINGERPRINT` stops trusting an agent (and `agent
//! --revoke FINGERPRINT` a station). Keys live in the config directory, private whatever the umask; only
//! fingerprints are ever printed. Edits keep the trust file's comments and order.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use link::{Fingerprint, Identity, Role, TrustFile};

use super::CommandResult;
use crate::link_client::default_config_dir;

/// Arguments of `station pair`.
#[derive(Debug, Args)]
pub struct PairArgs {
    /// Fingerprint of an agent to trust (64 hex digits, `:` separators allowed).
    #[arg(long, value_name = "FINGERPRINT", value_parser = fingerprint_text)]
    pub accept: Option<String>,
    /// Fingerprint of an agent to stop trusting (removed from the trust file; its comments stay).
    #[arg(long, value_name = "FINGERPRINT", value_parser = fingerprint_text)]
    pub revoke: Option<String>,
    /// Configuration directory holding the station's key and its trusted agents (default: the user's
    /// config directory, `~/.config/nao-station` on Linux).
    #[arg(long, value_name = "DIR")]
    pub config_dir: Option<PathBuf>,
}

/// A clap value parser that checks a fingerprint when the command line is read, so a bad one exits 2
/// with the flag named.
fn fingerprint_text(text: &str) -> Result<String, String> {
    text.parse::<Fingerprint>().map(|_| text.to_owned()).map_err(|_| {
        "expected 64 hex digits (`:` separators allowed), as `agent --print-fingerprint` prints".to_owned()
    })
}

/// Run `station pair`.
pub fn run(args: PairArgs) -> CommandResult {
    let directory = match args.config_dir {
        Some(directory) => directory,
        None => default_config_dir()?,
    };
    let identity = Identity::load_or_generate(&directory, Role::Station)?;
    let mut trust = TrustFile::open(&directory, Role::Agent)?;
    let mut changed = false;
    if let Some(text) = args.accept {
        let fingerprint: Fingerprint = text.parse()?;
        if trust.add(fingerprint) {
            changed = true;
            println!("accepted agent {fingerprint}");
        } else {
            println!("agent {fingerprint} was already trusted");
        }
    }
    if let Some(text) = args.revoke {
        let fingerprint: Fingerprint = text.parse()?;
        if !trust.remove(fingerprint) {
            return Err(format!(
                "--revoke {fingerprint}: that agent is not in {}; nothing changed",
                trust.path().display()
            )
            .into());
        }
        changed = true;
        println!("revoked agent {fingerprint}: station sessions started from now on refuse it");
    }
    if changed {
        trust.save()?;
    }
    println!("station fingerprint: {}", identity.fingerprint());
    println!(
        "give it to the agent with: agent --trust {}",
        identity.fingerprint()
    );
    let agents = trust.fingerprints();
    if agents.is_empty() {
        println!("no agents trusted yet: station pair --accept <agent fingerprint>");
    }
    for agent in agents {
        println!("trusted agent: {agent}");
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pairing_stores_the_accepted_agent_and_refuses_bad_fingerprints() {
        let directory = std::env::temp_dir().join(format!("station-pair-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&directory);
        let agent = Identity::generate(Role::Agent).expect("identity").fingerprint();
        let pair = |accept: Option<String>, revoke: Option<String>| {
            run(PairArgs {
                accept,
                revoke,
                config_dir: Some(directory.clone()),
            })
        };
        pair(Some(agent.to_string()), None).expect("pairs");
        let trusted = || {
            TrustFile::open(&directory, Role::Agent)
                .expect("loads")
                .contains(agent)
        };
        assert!(trusted());
        let error = pair(Some("nonsense".into()), None).expect_err("bad fingerprint");
        assert!(error.to_string().contains("nonsense"), "{error}");
        pair(None, Some(agent.to_string())).expect("revokes");
        assert!(!trusted());
        let error = pair(None, Some(agent.to_string())).expect_err("not trusted any more");
        assert!(error.to_string().contains("trusted-agents.txt"), "{error}");
        let _ = std::fs::remove_dir_all(&directory);
    }
}
