//! `station pad`: gamepad tools. `pad calibrate` is a terminal wizard: it waits for a pad, measures the
//! sticks at rest and then swept to their limits, and stores the calibration under the pad's UUID.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use calibration::file::{self, FileError};
use calibration::pad::{AxisMeasurement, PadAxes, PadCalibration, PadCalibrations};
use clap::{Args, Subcommand};

use super::CommandResult;
use crate::pad::{StickAxis, default_calibration_path};

/// Arguments of `station pad`.
#[derive(Debug, Args)]
pub struct PadArgs {
    /// What to do.
    #[command(subcommand)]
    pub action: PadAction,
}

/// `station pad` actions.
#[derive(Debug, Subcommand)]
pub enum PadAction {
    /// Calibrate a connected gamepad axis by axis.
    Calibrate {
        /// Calibration file to update (default: the station's configuration directory).
        #[arg(long)]
        file: Option<PathBuf>,
        /// Seconds to hold the sticks still.
        #[arg(long, default_value_t = 2.0, value_parser = pad_seconds, allow_negative_numbers = true)]
        rest_seconds: f64,
        /// Seconds to sweep the sticks around their limits.
        #[arg(long, default_value_t = 6.0, value_parser = pad_seconds, allow_negative_numbers = true)]
        sweep_seconds: f64,
    },
}

/// Run `station pad`.
pub fn run(args: PadArgs) -> CommandResult {
    match args.action {
        PadAction::Calibrate {
            file,
            rest_seconds,
            sweep_seconds,
        } => {
            let path = match file.or_else(default_calibration_path) {
                Some(path) => path,
                None => return Err("no configuration directory on this system: pass --file PATH".into()),
            };
            calibrate(path, seconds(rest_seconds)?, seconds(sweep_seconds)?)
        }
    }
}

/// A clap value parser for the wizard's durations, so a bad one exits 2 with the flag named.
fn pad_seconds(text: &str) -> Result<f64, String> {
    let value: f64 = text
        .trim()
        .parse()
        .map_err(|_| "expected seconds between 0 and 600, e.g. 2".to_owned())?;
    seconds(value).map(|_| value)
}

fn seconds(value: f64) -> Result<Duration, String> {
    if value.is_finite() && value > 0.0 && value < 600.0 {
        Ok(Duration::from_secs_f64(value))
    } else {
        Err(format!("duration {value} s must be between 0 and 600"))
    }
}

const AXES: [(StickAxis, gilrs::Axis, &str); 4] = [
    (StickAxis::LeftRoll, gilrs::Axis::LeftStickX, "left_roll"),
    (StickAxis::LeftPitch, gilrs::Axis::LeftStickY, "left_pitch"),
    (StickAxis::RightRoll, gilrs::Axis::RightStickX, "right_roll"),
    (StickAxis::RightPitch, gilrs::Axis::RightStickY, "right_pitch"),
];

/// Drain events and read the four axes for `duration`, passing each reading to `observe`.
fn watch(
    gilrs: &mut gilrs::Gilrs,
    pad: gilrs::GamepadId,
    duration: Duration,
    mut observe: impl FnMut(usize, f32),
) -> Result<(), String> {
    let start = Instant::now();
    while start.elapsed() < duration {
        while gilrs
            .next_event_blocking(Some(Duration::from_millis(5)))
            .is_some()
        {}
        let gamepad = gilrs.gamepad(pad);
        if !gamepad.is_connected() {
            return Err("the pad was disconnected during calibration; nothing saved".into());
        }
        for (index, (_, axis, _)) in AXES.iter().enumerate() {
            observe(index, gamepad.value(*axis));
        }
    }
    Ok(())
}

/// How long `pad calibrate` waits for a pad to appear.
const PAD_WAIT: Duration = Duration::from_secs(10);

fn calibrate(path: PathBuf, rest: Duration, sweep: Duration) -> CommandResult {
    let mut gilrs = match gilrs::GilrsBuilder::new().with_default_filters(false).build() {
        Ok(gilrs) => gilrs,
        Err(error) => {
            return Err(format!(
                "pad calibrate: gamepad input is unavailable on this system ({error}); nothing saved"
            )
            .into());
        }
    };
    println!("waiting up to {} s for a gamepad…", PAD_WAIT.as_secs());
    let deadline = Instant::now() + PAD_WAIT;
    let pad = loop {
        if let Some((id, _)) = gilrs.gamepads().next() {
            break id;
        }
        if Instant::now() > deadline {
            return Err(format!(
                "pad calibrate: no gamepad connected after {} s; connect one (USB or Bluetooth) and try \
                 again; nothing saved",
                PAD_WAIT.as_secs()
            )
            .into());
        }
        let _ = gilrs.next_event_blocking(Some(Duration::from_millis(100)));
    };
    let (uuid, name) = {
        let gamepad = gilrs.gamepad(pad);
        let uuid: String = gamepad.uuid().iter().map(|byte| format!("{byte:02x}")).collect();
        (uuid, gamepad.name().to_owned())
    };
    println!("calibrating {name} ({uuid})");
    // Let a freshly plugged pad settle before trusting any value.
    watch(&mut gilrs, pad, Duration::from_millis(300), |_, _| {})?;
    let mut measurements: [AxisMeasurement; 4] = Default::default();
    println!("1/2: leave both sticks alone for {:.0} s", rest.as_secs_f64());
    watch(&mut gilrs, pad, rest, |index, value| {
        measurements[index].observe_rest(value)
    })?;
    println!(
        "2/2: sweep both sticks around their full circles for {:.0} s",
        sweep.as_secs_f64()
    );
    watch(&mut gilrs, pad, sweep, |index, value| {
        measurements[index].observe_sweep(value)
    })?;
    let mut finished = Vec::new();
    for ((_, _, label), measurement) in AXES.iter().zip(&measurements) {
        let axis = measurement.finish(label)?;
        println!(
            "  {label:<11} centre {:+.3}, range {:+.3}..{:+.3}, deadband {}, expo {}",
            axis.centre, axis.minimum, axis.maximum, axis.deadband, axis.expo
        );
        finished.push(axis);
    }
    let [left_roll, left_pitch, right_roll, right_pitch] = finished[..] else {
        return Err("internal: expected four axes".into());
    };
    let mut store = match file::load::<PadCalibrations>(&path) {
        Ok(store) => store,
        Err(FileError::Io { source, .. }) if source.kind() == std::io::ErrorKind::NotFound => {
            PadCalibrations::default()
        }
        // A damaged file is kept (as .bak by the atomic write) rather than silently merged into.
        Err(error) => {
            eprintln!("{error}; starting a new calibration file");
            PadCalibrations::default()
        }
    };
    store.insert(
        uuid,
        PadCalibration {
            name,
            axes: PadAxes {
                left_roll,
                left_pitch,
                right_roll,
                right_pitch,
            },
        },
    );
    file::save(&path, &store)?;
    println!("saved {}", path.display());
    Ok(ExitCode::SUCCESS)
}
