//! Reading motion devices live (Linux): discovery by name, one reader thread per device, and a pad source
//! that takes its buttons from another source and its tilt from the motion sensors.

use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, UNIX_EPOCH};

use control::demonstrator::HandleTilts;
use protocol::Imu;

use super::axes::MotionDevice;
use super::evtest::MotionEvent;
use super::tracker::{MotionConfig, MotionTracker};
use control::pad::PadSource;
use control::pad::{PadProblems, PadSample};

const EV_SYN: u16 = 0;
const EV_ABS: u16 = 3;

#[derive(Debug)]
struct Trackers {
    /// The tracker driving each handle; a PlayStation pad's one tracker drives both.
    left: Option<MotionTracker>,
    right: Option<MotionTracker>,
    both: Option<MotionTracker>,
}

fn lock(trackers: &Mutex<Trackers>) -> MutexGuard<'_, Trackers> {
    trackers.lock().unwrap_or_else(PoisonError::into_inner)
}

fn convert(event: &evdev::InputEvent) -> Option<MotionEvent> {
    let time = event
        .timestamp()
        .duration_since(UNIX_EPOCH)
        .unwrap_or(Duration::ZERO);
    match event.event_type().0 {
        EV_ABS => Some(MotionEvent::Absolute {
            time,
            code: event.code(),
            value: event.value(),
        }),
        EV_SYN => Some(MotionEvent::Report { time }),
        _ => None,
    }
}

/// A pad whose handle tilts come from motion sensors and whose deadman, emergency stop and connection come
/// from `buttons` (usually the gilrs pad). The reference attitude is captured on each deadman press.
pub struct MotionPad {
    buttons: Box<dyn PadSource + Send>,
    trackers: Arc<Mutex<Trackers>>,
    devices: Vec<String>,
    deadman_was_held: bool,
}

impl MotionPad {
    /// Look for motion devices and start reading them. Without any, `buttons` is handed back with the
    /// reason, so the caller keeps using the sticks.
    pub fn discover(
        buttons: Box<dyn PadSource + Send>,
        config: MotionConfig,
    ) -> Result<Self, (Box<dyn PadSource + Send>, String)> {
        let trackers = Arc::new(Mutex::new(Trackers {
            left: None,
            right: None,
            both: None,
        }));
        let mut devices = Vec::new();
        for (path, mut device) in evdev::enumerate() {
            let name = device.name().unwrap_or_default().to_owned();
            let Some(kind) = MotionDevice::recognise(&name) else {
                continue;
            };
            {
                let mut slots = lock(&trackers);
                let slot = match kind {
                    MotionDevice::PlayStation => &mut slots.both,
                    MotionDevice::WiiRemote => &mut slots.right,
                    MotionDevice::Nunchuk => &mut slots.left,
                };
                if slot.is_some() {
                    continue;
                }
                *slot = Some(MotionTracker::new(kind.axes(), config));
            }
            devices.push(format!("{name} ({})", path.display()));
            let shared = Arc::clone(&trackers);
            let spawned = std::thread::Builder::new()
                .name("pad-motion".into())
                .spawn(move || {
                    // The thread ends when the device goes away (read error); a restarted station finds it again.
                    while let Ok(events) = device.fetch_events() {
                        let converted: Vec<MotionEvent> =
                            events.filter_map(|event| convert(&event)).collect();
                        let mut slots = lock(&shared);
                        let tracker = match kind {
                            MotionDevice::PlayStation => slots.both.as_mut(),
                            MotionDevice::WiiRemote => slots.right.as_mut(),
                            MotionDevice::Nunchuk => slots.left.as_mut(),
                        };
                        if let Some(tracker) = tracker {
                            converted.into_iter().for_each(|event| tracker.push(event));
                        }
                    }
                });
            if spawned.is_err() {
                devices.pop();
            }
        }
        if devices.is_empty() {
            return Err((
                buttons,
                "no motion-sensor device readable under /dev/input".into(),
            ));
        }
        Ok(MotionPad {
            buttons,
            trackers,
            devices,
            deadman_was_held: false,
        })
    }
}

impl PadSource for MotionPad {
    fn sample(&mut self, now: Duration, imu: Option<&Imu>) -> PadSample {
        let mut sample = self.buttons.sample(now, imu);
        let mut slots = lock(&self.trackers);
        let Trackers { left, right, both } = &mut *slots;
        let held = sample.connected && sample.deadman_held;
        if held != self.deadman_was_held {
            for tracker in [left.as_mut(), right.as_mut(), both.as_mut()]
                .into_iter()
                .flatten()
            {
                if held {
                    tracker.capture_reference();
                } else {
                    tracker.release();
                }
            }
            self.deadman_was_held = held;
        }
        let whole = both.as_ref().map(MotionTracker::tilt);
        sample.handles = HandleTilts {
            left: left
                .as_ref()
                .map(MotionTracker::tilt)
                .or(whole)
                .unwrap_or_default(),
            right: right
                .as_ref()
                .map(MotionTracker::tilt)
                .or(whole)
                .unwrap_or_default(),
        };
        // Motion needs no stick calibration: the reference capture is its calibration.
        sample.calibrated = sample.connected;
        sample
    }

    fn problems(&self) -> PadProblems {
        self.buttons.problems()
    }

    fn reset_emergency_stop(&mut self) {
        self.buttons.reset_emergency_stop();
    }

    fn describe(&self) -> String {
        format!(
            "{} with motion from {}",
            self.buttons.describe(),
            self.devices.join(", ")
        )
    }
}
