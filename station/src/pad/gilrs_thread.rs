//! The gilrs thread: gamepad events in, the latest [`PadSample`] out, behind a mutex the station polls.
//!
//! The thread owns the gilrs context (which is not `Send`), translates each event into a [`PadEvent`] for
//! the pure [`PadState`], and refreshes the sample's time at least every 10 ms so a consumer can tell a
//! living thread from a dead one. gilrs' own deadzone filters are off: the calibration does that, per pad.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use calibration::pad::PadCalibrations;
use protocol::Imu;

use super::buttons::{PadButton, PadButtons, StickAxis};
use super::state::{PadEvent, PadState};
use control::pad::PadSource;
use control::pad::{PadProblems, PadSample};

const POLL: Duration = Duration::from_millis(10);

/// The gamepad layer could not start (no udev, no permission, unsupported platform). The station says so
/// and works on without a pad.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("gamepad input unavailable: {reason}")]
pub struct PadUnavailable {
    /// What gilrs or the thread reported.
    pub reason: String,
}

/// A real gamepad read by a gilrs thread.
#[derive(Debug)]
pub struct GilrsPad {
    state: Arc<Mutex<PadState>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    epoch: Instant,
}

fn lock(state: &Mutex<PadState>) -> MutexGuard<'_, PadState> {
    // A panic in the pad thread must not take the station down; the state is plain data and stays usable.
    state.lock().unwrap_or_else(PoisonError::into_inner)
}

fn uuid_text(uuid: [u8; 16]) -> String {
    uuid.iter().map(|byte| format!("{byte:02x}")).collect()
}

impl GilrsPad {
    /// Start the thread. Times in samples are measured from `epoch`, the station's clock origin.
    pub fn start(
        buttons: PadButtons,
        calibrations: PadCalibrations,
        epoch: Instant,
    ) -> Result<Self, PadUnavailable> {
        let state = Arc::new(Mutex::new(PadState::new(buttons, calibrations)));
        let stop = Arc::new(AtomicBool::new(false));
        let (ready_sender, ready) = mpsc::channel();
        let thread = {
            let (state, stop) = (Arc::clone(&state), Arc::clone(&stop));
            std::thread::Builder::new()
                .name("gamepad".into())
                .spawn(move || run(state, stop, epoch, ready_sender))
                .map_err(|error| PadUnavailable {
                    reason: format!("cannot start the gamepad thread: {error}"),
                })?
        };
        match ready.recv() {
            Ok(Ok(())) => Ok(GilrsPad {
                state,
                stop,
                thread: Some(thread),
                epoch,
            }),
            Ok(Err(reason)) => Err(PadUnavailable { reason }),
            Err(_) => Err(PadUnavailable {
                reason: "the gamepad thread stopped while starting".into(),
            }),
        }
    }

    /// Replace the calibrations, e.g. after the wizard saved one.
    pub fn set_calibrations(&self, calibrations: PadCalibrations) {
        lock(&self.state).set_calibrations(calibrations);
    }

    /// UUID and name of the pad in use, if one is connected.
    pub fn active_pad(&self) -> Option<(String, String)> {
        lock(&self.state)
            .active_pad()
            .map(|(uuid, name)| (uuid.to_owned(), name.to_owned()))
    }

    /// The station-clock time now, on the pad's epoch.
    pub fn now(&self) -> Duration {
        self.epoch.elapsed()
    }
}

impl PadSource for GilrsPad {
    fn sample(&mut self, _now: Duration, _imu: Option<&Imu>) -> PadSample {
        lock(&self.state).sample()
    }

    fn problems(&self) -> PadProblems {
        lock(&self.state).problems().clone()
    }

    fn reset_emergency_stop(&mut self) {
        lock(&self.state).reset_emergency_stop();
    }

    fn describe(&self) -> String {
        match self.active_pad() {
            Some((uuid, name)) => format!("gamepad {name} ({uuid})"),
            None => "gamepad: none connected".into(),
        }
    }
}

impl Drop for GilrsPad {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            // A panicked pad thread has nothing left to clean up.
            let _ = thread.join();
        }
    }
}

fn translate(gilrs: &gilrs::Gilrs, event: gilrs::Event) -> Option<PadEvent> {
    let pad = usize::from(event.id);
    Some(match event.event {
        gilrs::EventType::Connected => {
            let gamepad = gilrs.gamepad(event.id);
            PadEvent::Connected {
                pad,
                uuid: uuid_text(gamepad.uuid()),
                name: gamepad.name().to_owned(),
            }
        }
        gilrs::EventType::Disconnected => PadEvent::Disconnected { pad },
        gilrs::EventType::AxisChanged(axis, value, _) => PadEvent::Axis {
            pad,
            axis: StickAxis::from_gilrs(axis)?,
            value,
        },
        gilrs::EventType::ButtonPressed(button, _) => PadEvent::Button {
            pad,
            button: PadButton::from_gilrs(button)?,
            pressed: true,
        },
        gilrs::EventType::ButtonReleased(button, _) => PadEvent::Button {
            pad,
            button: PadButton::from_gilrs(button)?,
            pressed: false,
        },
        _ => return None,
    })
}

/// After a pad settles, read where its sticks are, since a stick held still sends no events.
fn resync(gilrs: &gilrs::Gilrs, state: &mut PadState, pad: gilrs::GamepadId, now: Duration) {
    let gamepad = gilrs.gamepad(pad);
    for axis in [
        gilrs::Axis::LeftStickX,
        gilrs::Axis::LeftStickY,
        gilrs::Axis::RightStickX,
        gilrs::Axis::RightStickY,
    ] {
        if let Some(stick) = StickAxis::from_gilrs(axis) {
            let value = gamepad.value(axis);
            state.handle(
                now,
                PadEvent::Axis {
                    pad: usize::from(pad),
                    axis: stick,
                    value,
                },
            );
        }
    }
}

fn run(
    state: Arc<Mutex<PadState>>,
    stop: Arc<AtomicBool>,
    epoch: Instant,
    ready: mpsc::Sender<Result<(), String>>,
) {
    let mut gilrs = match gilrs::GilrsBuilder::new().with_default_filters(false).build() {
        Ok(gilrs) => gilrs,
        Err(error) => {
            // The receiver may have given up; then nobody is left to tell.
            let _ = ready.send(Err(error.to_string()));
            return;
        }
    };
    let mut unsettled: Vec<gilrs::GamepadId> = Vec::new();
    {
        let mut state = lock(&state);
        let now = epoch.elapsed();
        for (id, gamepad) in gilrs.gamepads() {
            state.handle(
                now,
                PadEvent::Connected {
                    pad: usize::from(id),
                    uuid: uuid_text(gamepad.uuid()),
                    name: gamepad.name().to_owned(),
                },
            );
            unsettled.push(id);
        }
    }
    let _ = ready.send(Ok(()));
    while !stop.load(Ordering::Relaxed) {
        let first = gilrs.next_event_blocking(Some(POLL));
        let mut state = lock(&state);
        let mut next = first;
        while let Some(event) = next {
            let now = epoch.elapsed();
            if matches!(event.event, gilrs::EventType::Connected) {
                unsettled.push(event.id);
            }
            if let Some(translated) = translate(&gilrs, event) {
                state.handle(now, translated);
            }
            next = gilrs.next_event();
        }
        let now = epoch.elapsed();
        if !state.settling(now) {
            for pad in unsettled.drain(..) {
                resync(&gilrs, &mut state, pad, now);
            }
        }
        state.touch(now);
    }
}
