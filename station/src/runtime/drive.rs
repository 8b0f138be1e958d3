//! [`Driver`]: the operator's walk request from the drive keys and the pad's sticks, gated the way
//! corrections are, as the `OperatorEvent::Steer` the core sends to the robot.
//!
//! - **Keys.** A terminal reports presses, not releases: a key counts as held for [`FIRST_HOLD`] after
//!   its first press (longer than the terminal's auto-repeat delay, 250–600 ms) and, once its
//!   auto-repeats arrive, for [`REPEAT_HOLD`] after the latest one; so a held key drives and a released
//!   one stops within [`REPEAT_HOLD`]. A terminal repeats only the last key pressed, so two directions at
//!   once (forward and turn) need the pad. The opposite key of the same axis cancels the first at once.
//! - **Sticks.** With the drive button held (and the deadman not: corrections keep the sticks), the left
//!   stick is forward and sideways, the right stick's sideways axis the turn; calibrated values within
//!   [`STICK_DEAD_ZONE`] are zero, the rest rescaled so the command starts from zero. Letting go of the
//!   drive button, an uncalibrated pad or a pad that disconnects gives zero at once.
//! - **Speed limit.** Full deflection is the agent's own limit (`protocol::WALK_VELOCITY_LIMITS`) times the
//!   operator's limit, one of [`LIMIT_STEPS`] percent.
//! - **Zero and the stop.** When nothing drives any more the request goes to zero once (the robot steps
//!   in place); the emergency stop (key or pad) zeroes it and ignores keys and sticks until the operator
//!   disarms. A walk that starts gets the request in force again, since the core forgets it when a walk
//!   ends.
//!
//! The driver is pure: the control loop calls it with its own clock, so the same code runs in the live
//! loop and in lockstep tests.

use std::collections::VecDeque;
use std::time::Duration;

use control::pad::PadSample;
use protocol::{WALK_VELOCITY_LIMITS, WalkVelocity};

use crate::ui::drive::{DriveKey, DriveSource, DriveStatus, SpeedLimitStep};

/// How long a key counts as held after its first press: longer than the usual auto-repeat delay.
pub const FIRST_HOLD: Duration = Duration::from_millis(600);

/// How long a key counts as held after one of its auto-repeats (which come every 30–50 ms).
pub const REPEAT_HOLD: Duration = Duration::from_millis(150);

/// Calibrated stick values within this of zero drive nothing.
pub const STICK_DEAD_ZONE: f32 = 0.15;

/// The operator's speed limits, percent of the agent's limits.
pub const LIMIT_STEPS: [u8; 4] = [25, 50, 75, 100];

/// The speed limit a session starts with, an index into [`LIMIT_STEPS`] (50 %).
pub const DEFAULT_LIMIT: usize = 1;

/// A request is sent again only when a component moved by more than this fraction of its range, so a
/// stick's jitter does not send a request every cycle.
pub const RESEND_FRACTION: f32 = 0.02;

/// The window the measured turn rate is averaged over.
pub const GYRO_WINDOW: Duration = Duration::from_secs(1);

#[derive(Debug, Clone, Copy)]
struct Hold {
    key: DriveKey,
    last: Duration,
    repeating: bool,
}

impl Hold {
    fn held(&self, now: Duration) -> bool {
        let hold = if self.repeating { REPEAT_HOLD } else { FIRST_HOLD };
        now.saturating_sub(self.last) < hold
    }
}

/// The operator's walk request, from keys and sticks.
#[derive(Debug, Clone)]
pub struct Driver {
    holds: Vec<Hold>,
    limit: usize,
    stopped: bool,
    sent: Option<WalkVelocity>,
    commanded: Option<WalkVelocity>,
    source: DriveSource,
    gyro: VecDeque<(Duration, f32)>,
}

impl Default for Driver {
    fn default() -> Self {
        Driver {
            holds: Vec::new(),
            limit: DEFAULT_LIMIT,
            stopped: false,
            sent: None,
            commanded: None,
            source: DriveSource::Idle,
            gyro: VecDeque::new(),
        }
    }
}

/// The key on the same axis pointing the other way.
fn opposite(key: DriveKey) -> DriveKey {
    match key {
        DriveKey::Forward => DriveKey::Backward,
        DriveKey::Backward => DriveKey::Forward,
        DriveKey::TurnLeft => DriveKey::TurnRight,
        DriveKey::TurnRight => DriveKey::TurnLeft,
        DriveKey::SidestepLeft => DriveKey::SidestepRight,
        DriveKey::SidestepRight => DriveKey::SidestepLeft,
    }
}

/// A stick value with the dead zone taken out: 0 inside it, then rescaled to reach ±1 at full deflection.
pub fn dead_zoned(value: f32) -> f32 {
    if !value.is_finite() || value.abs() <= STICK_DEAD_ZONE {
        return 0.0;
    }
    let magnitude = ((value.abs() - STICK_DEAD_ZONE) / (1.0 - STICK_DEAD_ZONE)).min(1.0);
    magnitude.copysign(value)
}

/// A deflection −1..1 of each component as a velocity: full deflection is the agent's limit that way.
fn scaled(forward: f32, left: f32, turn: f32, limit: f32) -> WalkVelocity {
    let side = |deflection: f32, [minimum, maximum]: [f32; 2]| {
        let reach = if deflection >= 0.0 { maximum } else { -minimum };
        deflection.clamp(-1.0, 1.0) * reach * limit
    };
    WalkVelocity {
        forward: side(forward, WALK_VELOCITY_LIMITS.forward),
        left: side(left, WALK_VELOCITY_LIMITS.left),
        turn: side(turn, WALK_VELOCITY_LIMITS.turn),
    }
}

fn moved(a: WalkVelocity, b: WalkVelocity) -> bool {
    let range = |[minimum, maximum]: [f32; 2]| (maximum - minimum) * RESEND_FRACTION;
    (a.forward - b.forward).abs() > range(WALK_VELOCITY_LIMITS.forward)
        || (a.left - b.left).abs() > range(WALK_VELOCITY_LIMITS.left)
        || (a.turn - b.turn).abs() > range(WALK_VELOCITY_LIMITS.turn)
}

impl Driver {
    /// A drive key was pressed (or auto-repeated) at `now`.
    pub fn press(&mut self, key: DriveKey, now: Duration) {
        self.holds.retain(|hold| hold.key != opposite(key));
        match self.holds.iter_mut().find(|hold| hold.key == key) {
            Some(hold) if hold.held(now) => {
                hold.last = now;
                hold.repeating = true;
            }
            Some(hold) => {
                *hold = Hold {
                    key,
                    last: now,
                    repeating: false,
                };
            }
            None => self.holds.push(Hold {
                key,
                last: now,
                repeating: false,
            }),
        }
    }

    /// Raise or lower the speed limit; returns the new limit, percent.
    pub fn change_limit(&mut self, step: SpeedLimitStep) -> u8 {
        self.limit = match step {
            SpeedLimitStep::Up => (self.limit + 1).min(LIMIT_STEPS.len() - 1),
            SpeedLimitStep::Down => self.limit.saturating_sub(1),
        };
        self.limit_percent()
    }

    /// The speed limit, percent of the agent's limits.
    pub fn limit_percent(&self) -> u8 {
        LIMIT_STEPS.get(self.limit).copied().unwrap_or(100)
    }

    /// An emergency stop was sent: zero, and nothing drives until [`Driver::disarm`].
    pub fn emergency_stop(&mut self) {
        self.stopped = true;
        self.holds.clear();
    }

    /// The operator disarmed, which clears the emergency stop.
    pub fn disarm(&mut self) {
        self.stopped = false;
        self.holds.clear();
    }

    /// A walk was asked for: the core forgot the last request when the previous walk ended, so the one in
    /// force is sent again.
    pub fn walk_started(&mut self) {
        self.sent = None;
    }

    /// The robot's measured yaw rate (gyroscope z, rad/s) at `now`, for the readout.
    pub fn observe_yaw_rate(&mut self, now: Duration, yaw_rate: f32) {
        if !yaw_rate.is_finite() {
            return;
        }
        self.gyro.push_back((now, yaw_rate));
        while self
            .gyro
            .front()
            .is_some_and(|(time, _)| now.saturating_sub(*time) > GYRO_WINDOW)
        {
            self.gyro.pop_front();
        }
    }

    fn pad_request(&self, sample: &PadSample, limit: f32) -> Option<WalkVelocity> {
        if !(sample.connected && sample.calibrated && sample.drive_held) || sample.deadman_held {
            return None;
        }
        let sticks = &sample.handles;
        // Stick roll is positive to the right; the request's left and turn are positive to the left.
        Some(scaled(
            dead_zoned(sticks.left.pitch),
            -dead_zoned(sticks.left.roll),
            -dead_zoned(sticks.right.roll),
            limit,
        ))
    }

    fn key_request(&mut self, now: Duration, limit: f32) -> Option<WalkVelocity> {
        self.holds.retain(|hold| hold.held(now));
        if self.holds.is_empty() {
            return None;
        }
        let axis = |positive: DriveKey, negative: DriveKey| {
            let held = |key| self.holds.iter().any(|hold| hold.key == key);
            f32::from(u8::from(held(positive))) - f32::from(u8::from(held(negative)))
        };
        Some(scaled(
            axis(DriveKey::Forward, DriveKey::Backward),
            axis(DriveKey::SidestepLeft, DriveKey::SidestepRight),
            axis(DriveKey::TurnLeft, DriveKey::TurnRight),
            limit,
        ))
    }

    /// The request to hand the core this step, if it changed: the pad's sticks when its drive button is
    /// held, else the keys held, else zero once after either let go.
    pub fn step(&mut self, now: Duration, pad: &PadSample) -> Option<WalkVelocity> {
        let limit = f32::from(self.limit_percent()) / 100.0;
        let (source, request) = if self.stopped {
            (DriveSource::Stopped, self.sent.map(|_| WalkVelocity::ZERO))
        } else if let Some(request) = self.pad_request(pad, limit) {
            self.holds.clear();
            (DriveSource::Pad, Some(request))
        } else if let Some(request) = self.key_request(now, limit) {
            (DriveSource::Keys, Some(request))
        } else {
            // Nothing drives: zero once something was sent, else nothing (the walk cruises).
            (DriveSource::Idle, self.sent.map(|_| WalkVelocity::ZERO))
        };
        self.source = source;
        let request = request?;
        self.commanded = Some(request);
        let send = match self.sent {
            None => true,
            Some(sent) => moved(sent, request) || (request == WalkVelocity::ZERO && sent != request),
        };
        if send {
            self.sent = Some(request);
            Some(request)
        } else {
            None
        }
    }

    /// The readout for the screen; `sending` is whether the core sends a request now (it does only while
    /// walking).
    pub fn status(&self, sending: bool) -> DriveStatus {
        let measured = (!self.gyro.is_empty()).then(|| {
            let sum: f32 = self.gyro.iter().map(|(_, rate)| rate).sum();
            sum / self.gyro.len() as f32
        });
        DriveStatus {
            commanded: self.commanded,
            sending,
            source: self.source,
            limit_percent: self.limit_percent(),
            measured_turn_rad_s: measured,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(milliseconds: u64) -> Duration {
        Duration::from_millis(milliseconds)
    }

    fn no_pad() -> PadSample {
        PadSample::default()
    }

    fn driving_pad(left_pitch: f32, left_roll: f32, right_roll: f32) -> PadSample {
        let mut sample = PadSample {
            connected: true,
            calibrated: true,
            drive_held: true,
            ..PadSample::default()
        };
        sample.handles.left.pitch = left_pitch;
        sample.handles.left.roll = left_roll;
        sample.handles.right.roll = right_roll;
        sample
    }

    /// Hold `key` from `from` to `until` the way a terminal repeats it: a first press, 500 ms of
    /// auto-repeat delay, then a repeat every 33 ms; step the driver every 12 ms; return every request.
    fn hold(driver: &mut Driver, key: DriveKey, from: u64, until: u64) -> Vec<(u64, WalkVelocity)> {
        let mut sent = Vec::new();
        let mut next_press = from;
        let mut now = from;
        while now <= until {
            if now >= next_press {
                driver.press(key, ms(now));
                next_press = if next_press == from {
                    from + 500
                } else {
                    next_press + 33
                };
            }
            if let Some(request) = driver.step(ms(now), &no_pad()) {
                sent.push((now, request));
            }
            now += 12;
        }
        sent
    }

    fn run(driver: &mut Driver, from: u64, until: u64, pad: &PadSample) -> Vec<(u64, WalkVelocity)> {
        (from..=until)
            .step_by(12)
            .filter_map(|now| driver.step(ms(now), pad).map(|request| (now, request)))
            .collect()
    }

    #[test]
    fn a_held_key_drives_through_the_repeat_delay_and_its_release_zeroes_within_the_repeat_hold() {
        let mut driver = Driver::default();
        let sent = hold(&mut driver, DriveKey::TurnLeft, 0, 2_000);
        // One request at the first press, at half the agent's turn limit; nothing new while it repeats.
        let half_turn = WALK_VELOCITY_LIMITS.turn[1] * 0.5;
        assert_eq!(sent.len(), 1, "{sent:?}");
        assert_eq!(sent[0].1.turn, half_turn);
        assert_eq!((sent[0].1.forward, sent[0].1.left), (0.0, 0.0));
        // The last repeat was at or before 2 000 ms; zero follows within REPEAT_HOLD, then nothing.
        let after = run(&mut driver, 2_004, 3_000, &no_pad());
        assert_eq!(after.len(), 1, "{after:?}");
        assert_eq!(after[0].1, WalkVelocity::ZERO);
        assert!(after[0].0 <= 2_000 + 150 + 12, "{after:?}");
    }

    #[test]
    fn a_tap_drives_for_the_first_hold_only() {
        let mut driver = Driver::default();
        driver.press(DriveKey::Forward, ms(0));
        let sent = run(&mut driver, 0, 1_200, &no_pad());
        assert_eq!(sent.len(), 2, "{sent:?}");
        assert_eq!(sent[0], (0, scaled(1.0, 0.0, 0.0, 0.5)));
        assert_eq!(sent[1].1, WalkVelocity::ZERO);
        assert!((600..=612).contains(&sent[1].0), "{sent:?}");
    }

    #[test]
    fn the_opposite_key_cancels_at_once_and_backward_uses_the_backward_limit() {
        let mut driver = Driver::default();
        driver.press(DriveKey::Forward, ms(0));
        assert!(driver.step(ms(0), &no_pad()).is_some());
        driver.press(DriveKey::Backward, ms(100));
        let request = driver.step(ms(100), &no_pad()).expect("backward");
        assert_eq!(request.forward, WALK_VELOCITY_LIMITS.forward[0] * 0.5);
    }

    #[test]
    fn the_screen_default_is_the_drivers_default() {
        assert_eq!(
            Driver::default().limit_percent(),
            crate::ui::drive::DEFAULT_LIMIT_PERCENT
        );
    }

    #[test]
    fn nothing_is_sent_before_anyone_drives() {
        let mut driver = Driver::default();
        assert!(run(&mut driver, 0, 5_000, &no_pad()).is_empty());
        assert_eq!(driver.status(true).commanded, None);
    }

    #[test]
    fn the_speed_limit_scales_full_deflection_and_stays_within_its_steps() {
        let mut driver = Driver::default();
        assert_eq!(driver.change_limit(SpeedLimitStep::Up), 75);
        assert_eq!(driver.change_limit(SpeedLimitStep::Up), 100);
        assert_eq!(driver.change_limit(SpeedLimitStep::Up), 100);
        driver.press(DriveKey::SidestepRight, ms(0));
        let request = driver.step(ms(0), &no_pad()).expect("sideways");
        assert_eq!(request.left, WALK_VELOCITY_LIMITS.left[0]);
        for _ in 0..6 {
            driver.change_limit(SpeedLimitStep::Down);
        }
        assert_eq!(driver.limit_percent(), 25);
    }

    #[test]
    fn sticks_drive_with_the_drive_button_and_a_dead_zone() {
        let mut driver = Driver::default();
        // Inside the dead zone: zero, from the pad.
        let request = driver
            .step(ms(0), &driving_pad(0.1, -0.1, 0.14))
            .expect("first pad request");
        assert_eq!(request, WalkVelocity::ZERO);
        assert_eq!(driver.status(true).source, DriveSource::Pad);
        // Full forward, stick to the right (step right), right stick to the left (turn left).
        let request = driver
            .step(ms(12), &driving_pad(1.0, 1.0, -1.0))
            .expect("full deflection");
        assert_eq!(request, scaled(1.0, -1.0, 1.0, 0.5));
        assert!(request.left < 0.0 && request.turn > 0.0);
        // Just past the dead zone the command starts near zero, not at the dead zone's value.
        assert!(dead_zoned(0.16) < 0.02 && dead_zoned(0.16) > 0.0);
        assert_eq!(dead_zoned(-1.0), -1.0);
        assert_eq!(dead_zoned(f32::NAN), 0.0);
    }

    #[test]
    fn the_pad_zeroes_on_release_on_disconnect_and_under_the_deadman() {
        for release in [
            // The drive button let go.
            PadSample {
                drive_held: false,
                ..driving_pad(1.0, 0.0, 0.0)
            },
            // The pad disconnected (its sample keeps the last sticks).
            PadSample {
                connected: false,
                ..driving_pad(1.0, 0.0, 0.0)
            },
            // The deadman held too: the sticks correct, they do not drive.
            PadSample {
                deadman_held: true,
                ..driving_pad(1.0, 0.0, 0.0)
            },
            // A pad without calibration never drives.
            PadSample {
                calibrated: false,
                ..driving_pad(1.0, 0.0, 0.0)
            },
        ] {
            let mut driver = Driver::default();
            assert!(driver.step(ms(0), &driving_pad(1.0, 0.0, 0.0)).is_some());
            assert_eq!(
                driver.step(ms(12), &release),
                Some(WalkVelocity::ZERO),
                "{release:?}"
            );
            assert_eq!(driver.step(ms(24), &release), None);
        }
    }

    #[test]
    fn the_emergency_stop_zeroes_and_ignores_keys_and_sticks_until_disarm() {
        let mut driver = Driver::default();
        driver.press(DriveKey::Forward, ms(0));
        assert!(driver.step(ms(0), &no_pad()).is_some());
        driver.emergency_stop();
        assert_eq!(driver.step(ms(12), &no_pad()), Some(WalkVelocity::ZERO));
        driver.press(DriveKey::Forward, ms(24));
        assert_eq!(driver.step(ms(24), &driving_pad(1.0, 0.0, 0.0)), None);
        assert_eq!(driver.status(false).source, DriveSource::Stopped);
        driver.disarm();
        driver.press(DriveKey::Forward, ms(36));
        assert!(
            driver
                .step(ms(36), &no_pad())
                .is_some_and(|request| request.forward > 0.0)
        );
    }

    #[test]
    fn a_new_walk_gets_the_request_in_force_again() {
        let mut driver = Driver::default();
        driver.press(DriveKey::TurnRight, ms(0));
        assert!(driver.step(ms(0), &no_pad()).is_some());
        assert_eq!(driver.step(ms(12), &no_pad()), None);
        driver.walk_started();
        assert!(
            driver
                .step(ms(24), &no_pad())
                .is_some_and(|request| request.turn < 0.0)
        );
    }

    #[test]
    fn stick_jitter_below_the_resend_fraction_sends_nothing_new() {
        let mut driver = Driver::default();
        assert!(driver.step(ms(0), &driving_pad(0.6, 0.0, 0.0)).is_some());
        assert_eq!(driver.step(ms(12), &driving_pad(0.605, 0.0, 0.0)), None);
        assert!(driver.step(ms(24), &driving_pad(0.8, 0.0, 0.0)).is_some());
    }

    #[test]
    fn the_measured_turn_is_the_mean_gyro_rate_of_the_last_second() {
        let mut driver = Driver::default();
        driver.observe_yaw_rate(ms(0), 1.0);
        driver.observe_yaw_rate(ms(1_500), 0.2);
        driver.observe_yaw_rate(ms(2_000), 0.4);
        driver.observe_yaw_rate(ms(2_010), f32::NAN);
        let measured = driver.status(true).measured_turn_rad_s.expect("measured");
        assert!((measured - 0.3).abs() < 1e-6, "{measured}");
    }
}
