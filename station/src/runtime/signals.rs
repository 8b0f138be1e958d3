//! SIGINT and SIGTERM end a live session cleanly: the recording is finished (summary written, synced) and
//! the terminal restored before the process exits, so a `kill` from a shell loses nothing. In the UI,
//! Ctrl-C arrives as a key and asks for confirmation like `q`; a real SIGINT comes from outside.

use std::time::Duration;

use logs::FinishHandle;

/// How long finishing the recording may take before the process exits anyway.
pub const FINISH_TIMEOUT: Duration = Duration::from_secs(3);

/// Watch for SIGINT and SIGTERM on a thread of its own. On either, finish the recording behind `handle`,
/// restore the terminal and exit with 128 + the signal number.
pub fn finish_on_signal(handle: Option<FinishHandle>) -> std::io::Result<()> {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    std::thread::Builder::new()
        .name("station-signals".into())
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
            let finished = handle.map(|handle| handle.finish_and_wait(FINISH_TIMEOUT));
            let _ = crate::ui::terminal::restore_terminal();
            match finished {
                Some(Ok(_)) => eprintln!("station: signal {number}: recording finished"),
                Some(Err(error)) => {
                    eprintln!("station: signal {number}: the recording could not be finished: {error}")
                }
                None => eprintln!("station: signal {number}"),
            }
            std::process::exit(128 + number);
        })?;
    Ok(())
}
