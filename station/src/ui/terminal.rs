//! [`run`]: the crossterm event loop around [`UiDriver`]. It owns the real terminal: raw mode and the
//! alternate screen are entered here and restored on every way out (return, error, panic).

use std::io::{self, Stdout, Write};
use std::sync::Once;
use std::sync::mpsc::Sender;
use std::time::{Duration, Instant};

use crossterm::event::{self, Event, KeyCode, KeyEvent, KeyEventKind, KeyModifiers};
use crossterm::terminal::{EnterAlternateScreen, LeaveAlternateScreen, disable_raw_mode, enable_raw_mode};
use ratatui::Terminal;
use ratatui::backend::CrosstermBackend;

pub use super::driver::{SharedSnapshot, SnapshotSource};

use super::action::OperatorAction;
use super::config::LoadedBindings;
use super::driver::UiDriver;
use super::keys::{Key, KeyPress};

/// Translate a crossterm key into the UI's own key type; `None` for keys the UI does not use.
pub fn key_press(event: KeyEvent) -> Option<KeyPress> {
    let key = match event.code {
        KeyCode::Char(character) => Key::Char(character),
        KeyCode::Enter => Key::Enter,
        KeyCode::Esc => Key::Escape,
        KeyCode::Left => Key::Left,
        KeyCode::Right => Key::Right,
        KeyCode::Up => Key::Up,
        KeyCode::Down => Key::Down,
        KeyCode::Tab => Key::Tab,
        KeyCode::Backspace => Key::Backspace,
        KeyCode::Home => Key::Home,
        KeyCode::End => Key::End,
        KeyCode::PageUp => Key::PageUp,
        KeyCode::PageDown => Key::PageDown,
        KeyCode::F(number) => Key::Function(number),
        _ => return None,
    };
    Some(KeyPress {
        key,
        control: event.modifiers.contains(KeyModifiers::CONTROL),
    })
}

/// Leave raw mode and the alternate screen (also for a signal handler that ends the process).
pub fn restore_terminal() -> io::Result<()> {
    // Raw mode first: it has the larger effect on the shell the operator returns to.
    let raw = disable_raw_mode();
    let mut stdout = io::stdout();
    let screen = crossterm::execute!(stdout, LeaveAlternateScreen, crossterm::cursor::Show);
    let _ = stdout.flush();
    raw.and(screen)
}

fn install_panic_hook() {
    static INSTALL: Once = Once::new();
    INSTALL.call_once(|| {
        let previous = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            let _ = restore_terminal();
            previous(info);
        }));
    });
}

/// Raw mode and the alternate screen for as long as it lives.
struct TerminalSession {
    terminal: Terminal<CrosstermBackend<Stdout>>,
}

impl TerminalSession {
    fn enter() -> io::Result<TerminalSession> {
        enable_raw_mode()?;
        let entered = crossterm::execute!(io::stdout(), EnterAlternateScreen, crossterm::cursor::Hide)
            .and_then(|()| Terminal::new(CrosstermBackend::new(io::stdout())));
        match entered {
            Ok(terminal) => Ok(TerminalSession { terminal }),
            Err(error) => {
                let _ = restore_terminal();
                Err(error)
            }
        }
    }
}

impl Drop for TerminalSession {
    fn drop(&mut self) {
        let _ = restore_terminal();
    }
}

fn send(actions: &Sender<OperatorAction>, produced: Vec<OperatorAction>) -> io::Result<()> {
    for action in produced {
        actions.send(action).map_err(|error| {
            io::Error::other(format!(
                "the station runtime no longer receives operator actions (lost: {})",
                error.0
            ))
        })?;
    }
    Ok(())
}

/// Run the operator UI until the operator quits. Draws the latest snapshot from `source` at most 30 times
/// a second and only when something changed, sends every operator action to `actions` as soon as its key
/// is pressed, and restores the terminal on every exit path. Returns an error if the terminal fails or
/// if the runtime stops receiving actions.
pub fn run(
    source: impl SnapshotSource,
    actions: Sender<OperatorAction>,
    bindings: impl Into<LoadedBindings>,
) -> io::Result<()> {
    install_panic_hook();
    let mut session = TerminalSession::enter()?;
    let mut driver = UiDriver::new(bindings);
    // https://no-color.org: any non-empty NO_COLOR turns colour off; symbols and words carry the states.
    driver.set_monochrome(std::env::var_os("NO_COLOR").is_some_and(|value| !value.is_empty()));
    loop {
        send(&actions, driver.refresh(&source))?;
        driver.draw_if_due(&mut session.terminal, Instant::now())?;
        if driver.should_quit() {
            break;
        }
        if !event::poll(driver.wait_time(Instant::now()))? {
            continue;
        }
        // Take every queued event before drawing, so a burst of keys costs one frame.
        loop {
            match event::read()? {
                Event::Key(key) if key.kind != KeyEventKind::Release => {
                    if let Some(press) = key_press(key) {
                        send(&actions, driver.key(press))?;
                    }
                }
                Event::Resize(_, _) => {
                    session.terminal.autoresize()?;
                    driver.invalidate();
                }
                _ => {}
            }
            if driver.should_quit() || !event::poll(Duration::ZERO)? {
                break;
            }
        }
    }
    drop(session);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn translates_keys_with_control() {
        let press = key_press(KeyEvent::new(KeyCode::Char('c'), KeyModifiers::CONTROL));
        assert_eq!(press, Some(KeyPress::CONTROL_C));
        let press = key_press(KeyEvent::new(KeyCode::Char('G'), KeyModifiers::SHIFT));
        assert_eq!(press, Some(KeyPress::char('G')));
        assert_eq!(
            key_press(KeyEvent::new(KeyCode::Char(' '), KeyModifiers::NONE)),
            Some(KeyPress::char(' '))
        );
        assert_eq!(key_press(KeyEvent::new(KeyCode::Null, KeyModifiers::NONE)), None);
    }
}
