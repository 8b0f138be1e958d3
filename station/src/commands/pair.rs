//! `station pair`: show this station's key fingerprint and accept an agent's.
//!
//! Pairing is mutual and manual: give the agent this station's fingerprint (`agent --trust FINGERPRINT`)
//! and give the station the agent's (`station pair --accept FINGERPRINT`, the agent prints it with
//! `agent --print-fingerprint`). Keys live in the config directory; only fingerprints are ever printed.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use link::{Fingerprint, Identity, Role, TrustStore};

use super::CommandResult;
use crate::link_client::default_config_dir;

/// Arguments of `station pair`.
#[derive(Debug, Args)]
pub struct PairArgs {
    /// Fingerprint of an agent to trust (64 hex digits, `:` separators allowed).
    #[arg(long, value_name = "FINGERPRINT")]
    pub accept: Option<String>,
    /// Configuration directory holding the station's key and its trusted agents (default: the user's
    /// config directory, `~/.config/nao-station` on Linux).
    #[arg(long, value_name = "DIR")]
    pub config_dir: Option<PathBuf>,
}

/// Run `station pair`.
pub fn run(args: PairArgs) -> CommandResult {
    let directory = match args.config_dir {
        Some(directory) => directory,
        None => default_config_dir()?,
    };
    let identity = Identity::load_or_generate(&directory, Role::Station)?;
    let trust = TrustStore::load(&directory, Role::Agent)?;
    if let Some(text) = args.accept {
        let fingerprint: Fingerprint = text.parse()?;
        trust.add(fingerprint);
        trust.save(&directory, Role::Agent)?;
        println!("accepted agent {fingerprint}");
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
        run(PairArgs {
            accept: Some(agent.to_string()),
            config_dir: Some(directory.clone()),
        })
        .expect("pairs");
        assert!(
            TrustStore::load(&directory, Role::Agent)
                .expect("loads")
                .contains(&agent)
        );
        let error = run(PairArgs {
            accept: Some("nonsense".into()),
            config_dir: Some(directory.clone()),
        })
        .expect_err("bad fingerprint");
        assert!(error.to_string().contains("nonsense"), "{error}");
        let _ = std::fs::remove_dir_all(&directory);
    }
}
