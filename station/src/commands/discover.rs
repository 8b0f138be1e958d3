//! `station discover`: list the robots whose agents' beacons this station hears, paired or not, each with
//! the fingerprint its signature proves ([`crate::fleet::discovery`] says why a signed UDP beacon).

use std::net::{SocketAddr, UdpSocket};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::Args;
use link::{Role, TrustFile};

use super::CommandResult;
use crate::fleet::{Inventory, discovery};
use crate::link_client::default_config_dir;

/// Arguments of `station discover`.
#[derive(Debug, Args)]
pub struct DiscoverArgs {
    /// The UDP address to listen on (the agents' `--beacon` port).
    #[arg(long, value_name = "ADDR", default_value = "0.0.0.0:47801")]
    pub listen: SocketAddr,
    /// How long to listen (beacons come once a second).
    #[arg(long, value_name = "SECONDS", default_value_t = 3.0, value_parser = super::positive_seconds)]
    pub seconds: f64,
    /// The station's configuration directory (its pinned agents and `robots.toml`).
    #[arg(long, value_name = "DIR")]
    pub config_dir: Option<PathBuf>,
    /// The robot inventory, to name the robots heard (default: `robots.toml` in the config directory,
    /// if it exists).
    #[arg(long, value_name = "FILE")]
    pub inventory: Option<PathBuf>,
}

/// Run `station discover`.
pub fn run(args: DiscoverArgs) -> CommandResult {
    let config_dir = match &args.config_dir {
        Some(directory) => directory.clone(),
        None => default_config_dir()?,
    };
    let trusted = TrustFile::open(&config_dir, Role::Agent)?.fingerprints();
    let inventory = match &args.inventory {
        Some(path) => Some(Inventory::load(path)?),
        None => {
            let path = Inventory::default_path(&config_dir);
            path.exists().then(|| Inventory::load(&path)).transpose()?
        }
    };
    let socket =
        UdpSocket::bind(args.listen).map_err(|error| format!("--listen {}: {error}", args.listen))?;
    eprintln!(
        "station discover: listening on {} for {:.0} s",
        args.listen, args.seconds
    );
    let heard = discovery::listen(
        &socket,
        Duration::from_secs_f64(args.seconds),
        &trusted,
        inventory.as_ref(),
    )
    .map_err(|error| format!("listening on {}: {error}", args.listen))?;
    print!("{}", discovery::table(&heard));
    Ok(ExitCode::SUCCESS)
}
