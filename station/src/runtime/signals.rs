//! SIGINT and SIGTERM end any station process cleanly: the recording open at that moment is finished and,
//! in a live session, the terminal restored before the process exits with 128 + the signal number. The
//! watcher itself is `session::signals`, shared with the lab's batch tools; this adds the operator UI's
//! terminal.

use logs::FinishHandle;

pub use session::signals::{FINISH_TIMEOUT, Terminal, set_current_recording, watch_signals};

/// Watch for SIGINT and SIGTERM on a thread of its own, for a live session: finish `handle`, restore the
/// terminal and exit.
pub fn finish_on_signal(handle: Option<FinishHandle>) -> std::io::Result<()> {
    set_current_recording(handle);
    watch_signals(Terminal::Restore(restore_terminal))
}

fn restore_terminal() {
    // Exiting anyway: a terminal that cannot be restored is all the operator could be told about.
    let _ = crate::ui::terminal::restore_terminal();
}
