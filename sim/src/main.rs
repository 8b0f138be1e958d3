//! The `sim` binary: serve the simulated NAO on a LoLA-compatible socket.
//!
//! `sim lola --socket /tmp/robocup --terrain flat:1.0,uphill:4:1.5,flat:1.0 --seed 7`

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

use clap::{Parser, Subcommand};
use sim::{Course, DisturbanceConfig, NoiseConfig, SimConfig, Simulation};

#[derive(Parser)]
#[command(name = "sim", about = "Loopback rigid-body NAO simulator")]
struct Arguments {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Serve 896-byte LoLA sensor frames every 12 ms on a Unix stream socket.
    Lola {
        /// Socket path (a real NAO's is /tmp/robocup).
        #[arg(long)]
        socket: PathBuf,
        /// Course, e.g. `flat`, `uphill:4`, `flat:1.0,uphill:4:1.5,flat:1.0`.
        #[arg(long, default_value = "flat")]
        terrain: String,
        /// Seed of every random draw.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Perfect sensors.
        #[arg(long)]
        no_noise: bool,
        /// No pushes, actuation noise or backlash.
        #[arg(long)]
        no_disturbances: bool,
        /// No random pushes, but actuation noise and backlash as usual: a robot standing where nobody
        /// touches it (the default pushes, sized for the walk, rock a standing robot by up to 0.1 rad).
        #[arg(long)]
        no_pushes: bool,
        /// Stop after this many seconds (default: run until killed).
        #[arg(long)]
        duration: Option<f64>,
    },
}

fn run(arguments: Arguments) -> Result<(), String> {
    match arguments.command {
        Command::Lola {
            socket,
            terrain,
            seed,
            no_noise,
            no_disturbances,
            no_pushes,
            duration,
        } => {
            let course = Course::parse(&terrain).map_err(|error| format!("--terrain: {error}"))?;
            let config = SimConfig {
                course,
                seed,
                noise: if no_noise {
                    NoiseConfig::none()
                } else {
                    NoiseConfig::default()
                },
                disturbances: if no_disturbances {
                    DisturbanceConfig::none()
                } else if no_pushes {
                    DisturbanceConfig {
                        push_rate: 0.0,
                        ..DisturbanceConfig::default()
                    }
                } else {
                    DisturbanceConfig::default()
                },
                // LoLA's stand-in in real time: the arms are servoed like the legs.
                arms: sim::ArmModel::Actuated,
                ..SimConfig::default()
            };
            let duration = match duration {
                Some(seconds) if seconds.is_finite() && seconds >= 0.0 => {
                    Some(Duration::from_secs_f64(seconds))
                }
                Some(seconds) => {
                    return Err(format!(
                        "--duration {seconds} must be a non-negative number of seconds"
                    ));
                }
                None => None,
            };
            let mut simulation = Simulation::new(config).map_err(|error| error.to_string())?;
            eprintln!(
                "sim: serving LoLA on {} (terrain {terrain}, seed {seed})",
                socket.display()
            );
            let statistics = sim::lola_server::serve(&mut simulation, &socket, duration)
                .map_err(|error| error.to_string())?;
            eprintln!("sim: {statistics:?}");
            Ok(())
        }
    }
}

fn main() -> ExitCode {
    match run(Arguments::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("sim: {message}");
            ExitCode::FAILURE
        }
    }
}
