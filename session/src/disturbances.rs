//! The disturbance flags that `station trial`, `station demonstrate`, `station run` and the operator UI
//! share: the pushes and the actuation errors of the simulator, lockstep or loopback.
//!
//! Their defaults are `sim::DisturbanceConfig::default()`, the frozen benchmark's profile
//! (docs/demonstration.md), so a command without them runs the benchmark's conditions. They exist so that a
//! researcher can ask how a policy fares under another profile (no pushes, the paper's carpet, stronger
//! pushes) without patching the simulator, and the profile used is printed in the trial report and written
//! into every recorded log's session metadata, because it changes what the policies face.

use std::time::Duration;

use clap::Args;
use serde::Serialize;
use sim::DisturbanceConfig;

/// The simulator's disturbances, as flags.
#[derive(Debug, Clone, Args)]
pub struct DisturbanceArgs {
    /// Mean pushes per second (a Poisson process); 0 turns the pushes off [default: 1/3, one push every
    /// 3 s on average].
    #[arg(long, default_value_t = DisturbanceConfig::default().push_rate, hide_default_value = true,
          allow_negative_numbers = true)]
    pub push_rate: f64,
    /// Impulse of each push, N·s, in a uniformly random horizontal direction.
    #[arg(long, default_value_t = DisturbanceConfig::default().push_impulse, allow_negative_numbers = true)]
    pub push_impulse: f64,
    /// How long each push lasts, milliseconds.
    #[arg(long, default_value_t = default_push_ms())]
    pub push_ms: u64,
    /// σ of the white noise added to every leg joint target each cycle, rad.
    #[arg(long, default_value_t = DisturbanceConfig::default().actuation_noise, allow_negative_numbers = true)]
    pub actuation_noise: f64,
    /// Gear backlash, degrees.
    #[arg(long, default_value_t = DisturbanceConfig::default().backlash.to_degrees(), allow_negative_numbers = true)]
    pub backlash_deg: f64,
}

impl Default for DisturbanceArgs {
    fn default() -> Self {
        DisturbanceArgs::of(&DisturbanceConfig::default())
    }
}

fn default_push_ms() -> u64 {
    DisturbanceArgs::default().push_ms
}

impl DisturbanceArgs {
    /// The flags that give `config`.
    pub fn of(config: &DisturbanceConfig) -> DisturbanceArgs {
        DisturbanceArgs {
            push_rate: config.push_rate,
            push_impulse: config.push_impulse,
            push_ms: u64::try_from(config.push_duration.as_millis()).unwrap_or(u64::MAX),
            actuation_noise: config.actuation_noise,
            backlash_deg: config.backlash.to_degrees(),
        }
    }

    /// The simulator's configuration, checked now so that a bad flag fails before the first (long) run,
    /// with the flag named.
    pub fn config(&self) -> Result<DisturbanceConfig, DisturbanceError> {
        let flags = [
            ("--push-rate", self.push_rate),
            ("--push-impulse", self.push_impulse),
            ("--actuation-noise", self.actuation_noise),
            ("--backlash-deg", self.backlash_deg),
        ];
        for (flag, value) in flags {
            if !(value.is_finite() && value >= 0.0) {
                return Err(DisturbanceError::Negative { flag, value });
            }
        }
        let config = DisturbanceConfig {
            push_rate: self.push_rate,
            push_impulse: self.push_impulse,
            push_duration: Duration::from_millis(self.push_ms),
            actuation_noise: self.actuation_noise,
            backlash: self.backlash_deg.to_radians(),
        };
        // The simulator's own bounds (say, at most 100 pushes a second) are checked with its names.
        let whole = sim::SimConfig {
            disturbances: config,
            ..sim::SimConfig::default()
        };
        whole
            .validate()
            .map_err(|error| DisturbanceError::bound(&error))?;
        Ok(config)
    }
}

/// A disturbance flag out of range, named.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DisturbanceError {
    /// Not a finite, non-negative number.
    #[error("{flag} {value}: must be a finite number, not negative")]
    Negative {
        /// The flag.
        flag: &'static str,
        /// What it was given.
        value: f64,
    },
    /// Beyond the simulator's bound for the field.
    #[error("{flag}: {message}")]
    Bound {
        /// The flag.
        flag: &'static str,
        /// The simulator's message, which names the field and the value.
        message: String,
    },
}

impl DisturbanceError {
    /// The simulator refused the profile; its message names the field, and this names the flag.
    fn bound(error: &sim::SimError) -> DisturbanceError {
        let message = error.to_string();
        let flag = [
            ("push_rate", "--push-rate"),
            ("push_impulse", "--push-impulse"),
            ("push_duration", "--push-ms"),
            ("actuation_noise", "--actuation-noise"),
            ("backlash", "--backlash-deg"),
        ]
        .into_iter()
        .find(|(field, _)| message.contains(field))
        .map_or("a disturbance flag", |(_, flag)| flag);
        DisturbanceError::Bound { flag, message }
    }
}

/// The profile as the trial report prints it and the logs record it, in plain units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DisturbanceRecord {
    /// Mean pushes per second.
    pub push_rate_hz: f64,
    /// Impulse of each push, N·s.
    pub push_impulse_ns: f64,
    /// Length of each push, s.
    pub push_duration_s: f64,
    /// Actuation noise σ, rad.
    pub actuation_noise_rad: f64,
    /// Backlash, rad.
    pub backlash_rad: f64,
    /// Whether this is the frozen benchmark's profile.
    pub frozen_benchmark: bool,
}

impl DisturbanceRecord {
    /// The record of `config`.
    pub fn of(config: &DisturbanceConfig) -> DisturbanceRecord {
        DisturbanceRecord {
            push_rate_hz: config.push_rate,
            push_impulse_ns: config.push_impulse,
            push_duration_s: config.push_duration.as_secs_f64(),
            actuation_noise_rad: config.actuation_noise,
            backlash_rad: config.backlash,
            frozen_benchmark: *config == DisturbanceConfig::default(),
        }
    }

    /// Write the profile into a log's session metadata, under `disturbances`: the one key every
    /// simulated session's log uses for it.
    pub fn note_in(config: &DisturbanceConfig, session: &mut logs::SessionInfo) {
        session
            .extra
            .insert("disturbances".into(), DisturbanceRecord::of(config).describe());
    }

    /// One line for a log's session metadata.
    pub fn describe(&self) -> String {
        format!(
            "pushes {:.4}/s of {:.3} N·s over {:.0} ms, actuation noise {:.4} rad, backlash {:.3}°{}",
            self.push_rate_hz,
            self.push_impulse_ns,
            self.push_duration_s * 1000.0,
            self.actuation_noise_rad,
            self.backlash_rad.to_degrees(),
            if self.frozen_benchmark {
                " (the frozen benchmark profile)"
            } else {
                ""
            }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Debug, Parser)]
    struct Command {
        #[command(flatten)]
        disturbances: DisturbanceArgs,
    }

    #[test]
    fn no_flags_give_the_frozen_profile() {
        let command = Command::parse_from(["test"]);
        let config = command.disturbances.config().unwrap();
        // The backlash goes through degrees and back.
        assert!((config.backlash - DisturbanceConfig::default().backlash).abs() < 1e-12);
        assert_eq!(config.push_rate, DisturbanceConfig::default().push_rate);
        assert_eq!(config.push_duration, Duration::from_millis(50));
        let frozen = DisturbanceRecord::of(&DisturbanceArgs::default().config().unwrap());
        assert!(frozen.frozen_benchmark, "{frozen:?}");
        assert!(frozen.describe().contains("frozen"));
    }

    #[test]
    fn pushes_can_be_turned_off_and_the_record_says_it_is_not_the_benchmark() {
        let command = Command::parse_from(["test", "--push-rate", "0"]);
        let record = DisturbanceRecord::of(&command.disturbances.config().unwrap());
        assert_eq!(record.push_rate_hz, 0.0);
        assert!(!record.frozen_benchmark);
        assert!(!record.describe().contains("frozen"));
    }

    #[test]
    fn bad_flags_are_refused_by_name() {
        let negative = Command::parse_from(["test", "--push-impulse=-1"]);
        let message = negative.disturbances.config().unwrap_err().to_string();
        assert!(
            message.contains("--push-impulse") && message.contains("-1"),
            "{message}"
        );
        let nan = Command::parse_from(["test", "--backlash-deg", "NaN"]);
        assert!(
            nan.disturbances
                .config()
                .unwrap_err()
                .to_string()
                .contains("--backlash-deg")
        );
        let too_many = Command::parse_from(["test", "--push-rate", "1000"]);
        let message = too_many.disturbances.config().unwrap_err().to_string();
        assert!(message.contains("--push-rate"), "{message}");
        let too_long = Command::parse_from(["test", "--push-ms", "20000"]);
        let message = too_long.disturbances.config().unwrap_err().to_string();
        assert!(message.contains("--push-ms"), "{message}");
    }

    #[test]
    fn the_push_rate_help_states_the_default_in_force() {
        // The help writes the default by hand ("1/3") instead of clap's 0.3333333333333333.
        assert_eq!(DisturbanceConfig::default().push_rate, 1.0 / 3.0);
        let help = <Command as clap::CommandFactory>::command()
            .render_long_help()
            .to_string();
        assert!(help.contains("[default: 1/3"), "{help}");
        assert!(!help.contains("0.333333"), "{help}");
    }
}
