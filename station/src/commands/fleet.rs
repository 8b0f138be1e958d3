//! `station fleet`: the fleet board in the terminal. Every robot of the inventory in one table, the
//! fleet-wide emergency stop on `Space`, and `Enter` to operate the selected robot in the usual view
//! while the others stay monitored (their heartbeats keep coming from the board's loop, which keeps
//! running beside the usual view). The model and the view are in [`crate::fleet::board`] and
//! [`crate::fleet::board_view`], the links in [`crate::fleet::monitor`].

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use clap::Args;
use crossterm::event::{self, Event, KeyCode, KeyEventKind};
use link::{Identity, Role, TrustStore};

use super::CommandResult;
use crate::fleet::board::{self, BoardAction, BoardKey};
use crate::fleet::monitor::Fleet;
use crate::fleet::{board_view, operate};

/// Arguments of `station fleet`.
#[derive(Debug, Args)]
pub struct FleetArgs {
    /// The robots to show, by inventory name; none: every robot.
    pub robots: Vec<String>,
    /// The robot inventory (default: `robots.toml` in the config directory).
    #[arg(long, value_name = "FILE")]
    pub inventory: Option<PathBuf>,
    /// The station's configuration directory (its key and pinned agents).
    #[arg(long, value_name = "DIR")]
    pub config_dir: Option<PathBuf>,
    /// Where each robot's recording goes (default: the station's log directory).
    #[arg(long, value_name = "DIR")]
    pub record_dir: Option<PathBuf>,
}

const NO_OPERATED: usize = usize::MAX;

fn board_key(code: KeyCode) -> Option<BoardKey> {
    match code {
        KeyCode::Char(' ') => Some(BoardKey::StopAll),
        KeyCode::Up | KeyCode::Char('k') => Some(BoardKey::Up),
        KeyCode::Down | KeyCode::Char('j') => Some(BoardKey::Down),
        KeyCode::Enter => Some(BoardKey::Operate),
        KeyCode::Char('q') => Some(BoardKey::Quit),
        _ => None,
    }
}

/// Run `station fleet`.
pub fn run(args: FleetArgs) -> CommandResult {
    if !crate::runtime::has_terminal() {
        return Err("the fleet board needs a terminal, and stdin or stdout is not one".into());
    }
    let super::FleetSelection {
        config_dir, robots, ..
    } = super::FleetSelection::resolve(
        args.config_dir.as_deref(),
        args.inventory.as_deref(),
        &args.robots,
    )?;
    let station = Identity::load_or_generate(&config_dir, Role::Station)?;
    let trust = TrustStore::load(&config_dir, Role::Agent)?;
    let mut fleet = Fleet::connect(&robots, &station, &trust)?;
    // Every robot records to its own file, named after it (crate::fleet::recording).
    fleet.start_recordings(args.record_dir.as_deref());
    let fleet = Arc::new(Mutex::new(fleet));
    let operated = Arc::new(AtomicUsize::new(NO_OPERATED));
    let stop_requested = Arc::new(AtomicBool::new(false));
    let quit = Arc::new(AtomicBool::new(false));
    // The board's loop: heartbeats at 10 Hz to every robot not operated, and the fleet stop, whatever
    // the terminal is doing (also while the usual view has it).
    let heartbeat = {
        let (fleet, operated, stop_requested, quit) = (
            Arc::clone(&fleet),
            Arc::clone(&operated),
            Arc::clone(&stop_requested),
            Arc::clone(&quit),
        );
        std::thread::Builder::new()
            .name("fleet-board".into())
            .spawn(move || {
                while !quit.load(Ordering::Relaxed) {
                    if let Ok(mut fleet) = fleet.lock() {
                        if stop_requested.swap(false, Ordering::Relaxed) {
                            fleet.stop_all();
                        }
                        let current = operated.load(Ordering::Relaxed);
                        fleet.tick((current != NO_OPERATED).then_some(current));
                    }
                    std::thread::sleep(Duration::from_millis(100));
                }
            })?
    };
    let result = board_loop(&fleet, &operated, &stop_requested);
    quit.store(true, Ordering::Relaxed);
    let _ = heartbeat.join();
    let finished = fleet
        .lock()
        .map(|mut fleet| fleet.finish_recordings())
        .unwrap_or_default();
    for outcome in finished {
        match outcome {
            Ok(path) => eprintln!("station fleet: recorded {}", path.display()),
            Err(error) => eprintln!("station fleet: a recording was not finished: {error}"),
        }
    }
    result?;
    Ok(ExitCode::SUCCESS)
}

fn board_loop(
    fleet: &Arc<Mutex<Fleet>>,
    operated: &Arc<AtomicUsize>,
    stop_requested: &Arc<AtomicBool>,
) -> std::io::Result<()> {
    let mut state = fleet.lock().map(|fleet| fleet.board()).unwrap_or_default();
    let mut terminal = ratatui::init();
    let outcome = loop {
        if let Ok(mut fleet) = fleet.lock() {
            let current = operated.load(Ordering::Relaxed);
            fleet.sample(&mut state, (current != NO_OPERATED).then_some(current));
        }
        if let Err(error) = terminal.draw(|frame| board_view::view(&state, frame)) {
            break Err(error);
        }
        match event::poll(Duration::from_millis(100)) {
            Ok(false) => continue,
            Ok(true) => {}
            Err(error) => break Err(error),
        }
        let key = match event::read() {
            Ok(Event::Key(key)) if key.kind != KeyEventKind::Release => key,
            Ok(_) => continue,
            Err(error) => break Err(error),
        };
        let Some(key) = board_key(key.code) else {
            continue;
        };
        match board::update(&mut state, key) {
            BoardAction::None => {}
            BoardAction::StopAll => {
                let at = fleet.lock().map(|fleet| fleet.elapsed()).unwrap_or_default();
                board::stop_sent(&mut state, at);
                stop_requested.store(true, Ordering::Relaxed);
            }
            BoardAction::Quit => break Ok(()),
            BoardAction::Operate(index) => {
                let robot = fleet.lock().ok().and_then(|fleet| {
                    fleet.robots().get(index).map(|robot| {
                        (
                            Arc::clone(&robot.link),
                            robot.entry.name.clone(),
                            robot.entry.imu_calibration.clone(),
                        )
                    })
                });
                let Some((link, name, imu_calibration)) = robot else {
                    continue;
                };
                ratatui::restore();
                operated.store(index, Ordering::Relaxed);
                if let Ok(mut fleet) = fleet.lock() {
                    fleet.set_recording(index, Some(format!("in the usual view, named after {name}")));
                }
                let stop = Arc::clone(stop_requested);
                let outcome = operate::operate(link, &name, imu_calibration.as_deref(), move || {
                    stop.store(true, Ordering::Relaxed)
                });
                operated.store(NO_OPERATED, Ordering::Relaxed);
                if let Ok(mut fleet) = fleet.lock() {
                    fleet.restore_recording(index);
                }
                terminal = ratatui::init();
                state.notice = Some(match outcome {
                    Ok(()) => format!("back from {name}"),
                    Err(error) => error,
                });
            }
        }
    };
    ratatui::restore();
    outcome
}
