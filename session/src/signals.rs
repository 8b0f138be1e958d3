//! SIGINT and SIGTERM end any station process cleanly: the recording open at that moment is finished
//! (summary written, synced) and, in a live session, the terminal restored before the process exits with
//! 128 + the signal number, so a `kill` from a shell loses nothing. Live sessions and batch tools
//! (`run`, `collect`, `demonstrate`) share one watcher; each recording registers itself while it is open
//! ([`set_current_recording`]). In the UI, Ctrl-C arrives as a key and asks for confirmation like `q`; a
//! real SIGINT comes from outside.

use std::sync::Mutex;
use std::time::Duration;

use logs::FinishHandle;

/// How long finishing the recording may take before the process exits anyway.
pub const FINISH_TIMEOUT: Duration = Duration::from_secs(3);

/// The recording a signal must finish: signals are process-wide, so this is too.
static CURRENT_RECORDING: Mutex<Option<FinishHandle>> = Mutex::new(None);

/// Whether the process owns a raw-mode terminal to restore.
#[derive(Debug, Clone, Copy)]
pub enum Terminal {
    /// The operator UI: run this (leave raw mode and the alternate screen) before exiting.
    Restore(fn()),
    /// A batch tool: stdout may be a JSON pipe, so write nothing to it.
    Untouched,
}

/// Register the recording a signal should finish (`None` once it is finished).
pub fn set_current_recording(handle: Option<FinishHandle>) {
    let mut current = CURRENT_RECORDING
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    *current = handle;
}

/// Watch for SIGINT and SIGTERM on a thread of its own. On either, finish the current recording, restore
/// the terminal if asked, and exit with 128 + the signal number.
pub fn watch_signals(terminal: Terminal) -> std::io::Result<()> {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    std::thread::Builder::new()
        .name("session-signals".into())
        .spawn(move || {
            use tokio::signal::unix::{SignalKind, signal};
            let received = runtime.block_on(async {
                let (Ok(mut terminate), Ok(mut interrupt)) =
                    (signal(SignalKind::terminate()), signal(SignalKind::interrupt()))
                else {
                    return None;
                };
                tokio::select! {
                    _ = terminate.recv() => Some(15),
                    _ = interrupt.recv() => Some(2),
                }
            });
            let Some(number) = received else { return };
            let handle = CURRENT_RECORDING
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .take();
            let finished = handle.map(|handle| handle.finish_and_wait(FINISH_TIMEOUT));
            if let Terminal::Restore(restore) = terminal {
                restore();
            }
            match finished {
                Some(Ok(report)) => eprintln!(
                    "{}: signal {number}: recording finished: {} messages in {}",
                    program_name(),
                    report.messages_written,
                    report.path.display()
                ),
                Some(Err(error)) => {
                    eprintln!(
                        "{}: signal {number}: the recording could not be finished: {error}",
                        program_name()
                    )
                }
                None => eprintln!("{}: signal {number}", program_name()),
            }
            std::process::exit(128 + number);
        })?;
    Ok(())
}

/// The running binary's name (`station`, `lab`), for messages on stderr.
fn program_name() -> String {
    std::env::args_os()
        .next()
        .and_then(|path| {
            std::path::Path::new(&path)
                .file_name()
                .map(|name| name.to_string_lossy().into_owned())
        })
        .unwrap_or_else(|| "station".to_owned())
}
