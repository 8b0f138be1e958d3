//! [`UiDriver`]: the terminal loop's decisions without the terminal. It takes new snapshots from a
//! [`SnapshotSource`], feeds keys through [`update`], and draws only when something changed: at most once
//! per [`FRAME_INTERVAL`] after a key or a resize, once per [`DATA_INTERVAL`] for new data alone. It is generic over the ratatui backend and takes the time as an argument, so the
//! frame cap is tested with `TestBackend` and made-up instants.

use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use ratatui::Terminal;
use ratatui::backend::Backend;

use super::action::OperatorAction;
use super::config::LoadedBindings;
use super::keys::KeyPress;
use super::snapshot::UiSnapshot;
use super::state::{Observation, UiInput, UiState};
use super::update::update;
use super::view::view;

/// The shortest time between two redraws after a key or a resize: 30 frames per second at most, so the
/// operator sees a key's effect (the red stop banner) at once.
pub const FRAME_INTERVAL: Duration = Duration::from_millis(34);

/// The shortest time between two redraws for new data alone: 10 a second. The runtime publishes at the
/// 83 Hz body cycle; a person reads no more than this, and drawing more costs CPU on a small robot laptop
/// (docs/ui.md, "Measured").
pub const DATA_INTERVAL: Duration = Duration::from_millis(100);

/// Where the UI gets the runtime's latest snapshot. The UI never waits for a new one: it draws whatever is
/// latest, and checks the generation to know whether anything changed.
pub trait SnapshotSource {
    /// A number that changes whenever a new snapshot is published.
    fn generation(&self) -> u64;
    /// Copy the latest snapshot into `target`, reusing its allocations.
    fn copy_latest(&self, target: &mut UiSnapshot);
}

#[derive(Debug, Default)]
struct Published {
    generation: u64,
    snapshot: UiSnapshot,
}

/// A [`SnapshotSource`] the runtime publishes into from any thread. The lock is held only for a copy,
/// never while drawing, so publishing waits at most microseconds.
#[derive(Debug, Clone, Default)]
pub struct SharedSnapshot {
    inner: Arc<Mutex<Published>>,
}

impl SharedSnapshot {
    /// A source holding `snapshot`.
    pub fn new(snapshot: UiSnapshot) -> Self {
        SharedSnapshot {
            inner: Arc::new(Mutex::new(Published {
                generation: 1,
                snapshot,
            })),
        }
    }

    /// Replace the snapshot.
    pub fn publish(&self, snapshot: UiSnapshot) {
        self.update(|published| *published = snapshot);
    }

    /// Change the snapshot in place (e.g. push one sensor frame) and mark it new.
    pub fn update(&self, change: impl FnOnce(&mut UiSnapshot)) {
        // A panic elsewhere while holding the lock leaves plain data behind; showing it beats showing nothing.
        let mut published = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
        change(&mut published.snapshot);
        published.generation = published.generation.wrapping_add(1);
    }

    /// Look at the snapshot without changing it (the UI is not woken).
    pub fn read<R>(&self, look: impl FnOnce(&UiSnapshot) -> R) -> R {
        let published = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
        look(&published.snapshot)
    }
}

impl SnapshotSource for SharedSnapshot {
    fn generation(&self) -> u64 {
        self.inner
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .generation
    }

    fn copy_latest(&self, target: &mut UiSnapshot) {
        let published = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
        target.clone_from(&published.snapshot);
    }
}

/// The loop's state: the UI state, the snapshot being shown, and when the screen was last drawn.
#[derive(Debug)]
pub struct UiDriver {
    state: UiState,
    snapshot: UiSnapshot,
    seen_generation: Option<u64>,
    dirty: bool,
    /// The pending redraw answers a key or a resize, so it may come after [`FRAME_INTERVAL`] rather than
    /// [`DATA_INTERVAL`].
    urgent: bool,
    last_draw: Option<Instant>,
}

impl UiDriver {
    /// A driver with these bindings, nothing drawn yet.
    pub fn new(bindings: impl Into<LoadedBindings>) -> Self {
        UiDriver {
            state: UiState::new(bindings),
            snapshot: UiSnapshot::default(),
            seen_generation: None,
            dirty: true,
            urgent: true,
            last_draw: None,
        }
    }

    /// Draw without colour (`NO_COLOR`).
    pub fn set_monochrome(&mut self, monochrome: bool) {
        self.state.set_monochrome(monochrome);
        self.dirty = true;
    }

    /// The UI state.
    pub fn state(&self) -> &UiState {
        &self.state
    }

    /// Take the source's snapshot if it is new, and return what that changed (the wizard may react).
    pub fn refresh(&mut self, source: &impl SnapshotSource) -> Vec<OperatorAction> {
        let generation = source.generation();
        if self.seen_generation == Some(generation) {
            return Vec::new();
        }
        source.copy_latest(&mut self.snapshot);
        self.seen_generation = Some(generation);
        self.dirty = true;
        update(
            &mut self.state,
            UiInput::Observe(Observation::from_snapshot(&self.snapshot)),
        )
    }

    /// Handle a key at once (actions are never held back by the frame cap).
    pub fn key(&mut self, press: KeyPress) -> Vec<OperatorAction> {
        self.dirty = true;
        self.urgent = true;
        update(&mut self.state, UiInput::Key(press))
    }

    /// Redraw on the next chance (the terminal was resized).
    pub fn invalidate(&mut self) {
        self.dirty = true;
        self.urgent = true;
    }

    fn interval(&self) -> Duration {
        if self.urgent {
            FRAME_INTERVAL
        } else {
            DATA_INTERVAL
        }
    }

    /// Draw if something changed and the frame interval has passed. Returns whether it drew.
    pub fn draw_if_due<B: Backend>(
        &mut self,
        terminal: &mut Terminal<B>,
        now: Instant,
    ) -> Result<bool, B::Error> {
        let due = self
            .last_draw
            .is_none_or(|last| now.saturating_duration_since(last) >= self.interval());
        if !self.dirty || !due {
            return Ok(false);
        }
        terminal.draw(|frame| view(&self.state, &self.snapshot, frame))?;
        self.dirty = false;
        self.urgent = false;
        self.last_draw = Some(now);
        Ok(true)
    }

    /// How long to wait for terminal events before looking again: until the next frame is due when a
    /// redraw is pending, else one frame interval (to notice new snapshots). Never zero, so the loop sleeps.
    pub fn wait_time(&self, now: Instant) -> Duration {
        let minimum = Duration::from_millis(1);
        match self.last_draw {
            Some(last) if self.dirty => self
                .interval()
                .saturating_sub(now.saturating_duration_since(last))
                .max(minimum),
            _ => FRAME_INTERVAL,
        }
    }

    /// Whether the operator has quit.
    pub fn should_quit(&self) -> bool {
        self.state.should_quit()
    }
}
