//! The LEDs as status lights, so that someone standing beside the robot sees what the agent is doing
//! without a screen, as SPL robots show their game state on the chest button.
//!
//! | LED | colour | meaning |
//! |---|---|---|
//! | chest, eyes | green | armed |
//! | chest, eyes | blue | disarmed, nothing wrong |
//! | chest, eyes | yellow | a failsafe has taken over (holding a stand, sitting down or seated): re-arm |
//! | chest, eyes | purple | the robot fell: stand it up, then re-arm |
//! | chest, eyes | red | emergency stop latched |
//! | ears | all segments on | a station is connected and its heartbeats are fresh |
//! | ears | half on, alternating each second | the station's heartbeats stopped |
//! | ears | off | no station has ever connected since the agent started |
//!
//! Feet and skull stay dark. The eyes show the chest colour at half intensity.

use std::time::Duration;

use protocol::lola::{EyeLeds, Leds, Rgb};
use protocol::{AgentState, ArmState, WatchdogState};

/// Heartbeats older than this light the ears as stale (the station sends them at 10 Hz).
pub const FRESH_HEARTBEAT: Duration = Duration::from_millis(500);

/// How the station link looks from the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkHealth {
    /// No station has completed a handshake since start-up.
    NeverConnected,
    /// Heartbeats are fresh.
    Fresh,
    /// Heartbeats stopped.
    Stale,
}

const fn rgb(red: f32, green: f32, blue: f32) -> Rgb {
    Rgb { red, green, blue }
}

const GREEN: Rgb = rgb(0.0, 1.0, 0.0);
const BLUE: Rgb = rgb(0.0, 0.0, 1.0);
const YELLOW: Rgb = rgb(1.0, 1.0, 0.0);
const PURPLE: Rgb = rgb(1.0, 0.0, 1.0);
const RED: Rgb = rgb(1.0, 0.0, 0.0);

/// The chest colour for a state: the most urgent condition wins.
pub fn chest_colour(state: &AgentState) -> Rgb {
    if state.arm == ArmState::EmergencyStopped {
        RED
    } else if state.fall_detected {
        PURPLE
    } else if state.watchdog != WatchdogState::Nominal {
        YELLOW
    } else if state.arm == ArmState::Armed {
        GREEN
    } else {
        BLUE
    }
}

/// Every LED for `state` and `link` at robot time `now`.
pub fn status_leds(state: &AgentState, link: LinkHealth, now: Duration) -> Leds {
    let chest = chest_colour(state);
    let eye = EyeLeds {
        red: [chest.red * 0.5; 8],
        green: [chest.green * 0.5; 8],
        blue: [chest.blue * 0.5; 8],
    };
    let ear = |even_second: bool| -> [f32; 10] {
        std::array::from_fn(|segment| match link {
            LinkHealth::NeverConnected => 0.0,
            LinkHealth::Fresh => 1.0,
            LinkHealth::Stale => {
                if (segment < 5) == even_second {
                    1.0
                } else {
                    0.0
                }
            }
        })
    };
    let even_second = now.as_secs().is_multiple_of(2);
    Leds {
        chest,
        left_eye: eye,
        right_eye: eye,
        left_ear: ear(even_second),
        right_ear: ear(even_second),
        ..Leds::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_most_urgent_state_colours_the_chest() {
        let mut state = AgentState::default();
        assert_eq!(chest_colour(&state), BLUE);
        state.arm = ArmState::Armed;
        assert_eq!(chest_colour(&state), GREEN);
        state.watchdog = WatchdogState::HoldingStand;
        assert_eq!(chest_colour(&state), YELLOW);
        state.fall_detected = true;
        assert_eq!(chest_colour(&state), PURPLE);
        state.arm = ArmState::EmergencyStopped;
        assert_eq!(chest_colour(&state), RED);
    }

    #[test]
    fn ears_show_the_link() {
        let state = AgentState::default();
        let off = status_leds(&state, LinkHealth::NeverConnected, Duration::ZERO);
        assert!(off.left_ear.iter().all(|value| *value == 0.0));
        let fresh = status_leds(&state, LinkHealth::Fresh, Duration::ZERO);
        assert!(fresh.right_ear.iter().all(|value| *value == 1.0));
        let stale = status_leds(&state, LinkHealth::Stale, Duration::ZERO);
        let later = status_leds(&state, LinkHealth::Stale, Duration::from_secs(1));
        assert_eq!(stale.left_ear.iter().sum::<f32>(), 5.0);
        assert_ne!(stale.left_ear, later.left_ear, "stale ears alternate");
    }
}
