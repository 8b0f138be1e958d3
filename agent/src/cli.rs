//! The `agent` command line.

use std::net::SocketAddr;
use std::path::PathBuf;

use clap::{Parser, ValueEnum};

/// Which body the agent drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BodyKind {
    /// The real robot through the LoLA socket.
    Lola,
    /// The rigid-body simulator.
    Sim,
    /// A physics-free stand-in: joints follow their targets with a lag (fast tests).
    StandIn,
}

/// The robot-side agent of the NAO control station.
#[derive(Debug, Parser)]
#[command(name = "agent", version, about)]
pub struct AgentCli {
    /// The body to drive (not needed with `--print-fingerprint` or `--status`, nor with `--trust` or
    /// `--revoke`, which then only edit the config directory and exit).
    #[arg(
        long,
        value_enum,
        required_unless_present_any = ["print_fingerprint", "status", "trust", "revoke"]
    )]
    pub body: Option<BodyKind>,
    /// The LoLA socket (with `--body lola`).
    #[arg(long, value_name = "PATH", default_value = crate::body::lola::DEFAULT_SOCKET)]
    pub lola_socket: PathBuf,
    /// Terrain course for `--body sim`, e.g. `flat` or `uphill:4`.
    #[arg(long, value_name = "COURSE", default_value = "flat")]
    pub terrain: String,
    /// Seed of the simulator's noise and disturbances.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// With `--body sim`: no random pushes (noise and backlash stay), as `sim lola --no-pushes`; for a
    /// test about something else than falls.
    #[arg(long)]
    pub no_pushes: bool,
    /// With `--body sim`: hold the simulated arms rigid at the hanging pose instead of servoing them.
    /// About 2.3 times cheaper a cycle (docs/sim.md, "Speed"), for running many simulated robots on one
    /// machine (the fleet scale experiment); fall protection's arm poses then do nothing.
    #[arg(long)]
    pub rigid_arms: bool,
    /// UDP address to listen on for the station.
    #[arg(long, value_name = "ADDR", default_value = "0.0.0.0:47800")]
    pub listen: SocketAddr,
    /// Where the agent keeps its key pair and the trusted station fingerprints
    /// (default `$HOME/.config/nao-agent`).
    #[arg(long, value_name = "DIR")]
    pub config_dir: Option<PathBuf>,
    /// Trust this station fingerprint (saved in the config directory; a running agent picks it up within a
    /// second).
    #[arg(long, value_name = "FINGERPRINT")]
    pub trust: Vec<String>,
    /// Stop trusting this station fingerprint (removed from the config directory; a running agent drops
    /// the station's connection within a second, or at once on SIGHUP).
    #[arg(long, value_name = "FINGERPRINT")]
    pub revoke: Vec<String>,
    /// Send a signed discovery beacon to this address once a second (repeatable), e.g. the robots'
    /// broadcast address `255.255.255.255:47801`; `station discover` lists what it hears.
    #[arg(long, value_name = "ADDR")]
    pub beacon: Vec<SocketAddr>,
    /// The robot's name in its beacon (default: the host name).
    #[arg(long, value_name = "NAME")]
    pub name: Option<String>,
    /// Print the agent's fingerprint and exit.
    #[arg(long)]
    pub print_fingerprint: bool,
    /// Print the running agent's counters and state (from its status file) and exit: 0 if it runs, 1 if
    /// not.
    #[arg(long)]
    pub status: bool,
    /// The status file the agent rewrites every second and `--status` reads (default
    /// `$RUNTIME_DIRECTORY/status`; `--status` falls back to /run/nao-agent/status).
    #[arg(long, value_name = "PATH")]
    pub status_file: Option<PathBuf>,
}

impl AgentCli {
    /// The config directory to use.
    pub fn config_directory(&self) -> PathBuf {
        self.config_dir.clone().unwrap_or_else(|| {
            std::env::var_os("HOME")
                .map(PathBuf::from)
                .unwrap_or_else(|| PathBuf::from("."))
                .join(".config")
                .join("nao-agent")
        })
    }
}
