//! The IMU history the screen charts: the seven signals the terrain classifier reads (AngX, AngY, GyrX,
//! GyrY, AccX, AccY, AccZ), each in its own fixed-capacity ring.

use protocol::Imu;

use super::ring::Ring;

/// How many samples of each signal are kept: about three seconds at the 83 Hz body cycle.
pub const IMU_HISTORY_CAPACITY: usize = 256;

/// One of the seven classifier signals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ImuSignal {
    /// Torso roll (LoLA AngleX), rad.
    #[default]
    AngleX,
    /// Torso pitch (LoLA AngleY), rad.
    AngleY,
    /// Angular rate about X, rad/s.
    GyroscopeX,
    /// Angular rate about Y, rad/s.
    GyroscopeY,
    /// Specific force along X, m/s².
    AccelerometerX,
    /// Specific force along Y, m/s².
    AccelerometerY,
    /// Specific force along Z, m/s² (about −9.8 upright).
    AccelerometerZ,
}

impl ImuSignal {
    /// All seven, in the classifier's order.
    pub const ALL: [ImuSignal; 7] = [
        ImuSignal::AngleX,
        ImuSignal::AngleY,
        ImuSignal::GyroscopeX,
        ImuSignal::GyroscopeY,
        ImuSignal::AccelerometerX,
        ImuSignal::AccelerometerY,
        ImuSignal::AccelerometerZ,
    ];

    /// The short name used in the papers and on screen.
    pub fn label(self) -> &'static str {
        match self {
            ImuSignal::AngleX => "AngX",
            ImuSignal::AngleY => "AngY",
            ImuSignal::GyroscopeX => "GyrX",
            ImuSignal::GyroscopeY => "GyrY",
            ImuSignal::AccelerometerX => "AccX",
            ImuSignal::AccelerometerY => "AccY",
            ImuSignal::AccelerometerZ => "AccZ",
        }
    }

    /// The SI unit.
    pub fn unit(self) -> &'static str {
        match self {
            ImuSignal::AngleX | ImuSignal::AngleY => "rad",
            ImuSignal::GyroscopeX | ImuSignal::GyroscopeY => "rad/s",
            _ => "m/s²",
        }
    }

    /// Position in [`ImuSignal::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The next signal, wrapping around.
    pub fn next(self) -> ImuSignal {
        Self::ALL[(self.index() + 1) % Self::ALL.len()]
    }

    /// This signal's value in one IMU reading.
    pub fn read(self, imu: &Imu) -> f32 {
        match self {
            ImuSignal::AngleX => imu.angles.roll,
            ImuSignal::AngleY => imu.angles.pitch,
            ImuSignal::GyroscopeX => imu.gyroscope.x,
            ImuSignal::GyroscopeY => imu.gyroscope.y,
            ImuSignal::AccelerometerX => imu.accelerometer.x,
            ImuSignal::AccelerometerY => imu.accelerometer.y,
            ImuSignal::AccelerometerZ => imu.accelerometer.z,
        }
    }
}

/// Signals the IMU panel charts together, side by side on one fixed, labelled scale, in the Pose panel's
/// units: angles in degrees, rates in degrees per second (the rings keep the robot's SI values).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImuGroup {
    /// AngX and AngY, degrees.
    Angles,
    /// GyrX and GyrY, degrees per second.
    Rates,
    /// AccX and AccY, m/s².
    HorizontalAcceleration,
    /// AccZ, m/s² (about −9.8 upright).
    VerticalAcceleration,
}

impl ImuGroup {
    /// The group a signal is charted in.
    pub fn of(signal: ImuSignal) -> ImuGroup {
        match signal {
            ImuSignal::AngleX | ImuSignal::AngleY => ImuGroup::Angles,
            ImuSignal::GyroscopeX | ImuSignal::GyroscopeY => ImuGroup::Rates,
            ImuSignal::AccelerometerX | ImuSignal::AccelerometerY => ImuGroup::HorizontalAcceleration,
            ImuSignal::AccelerometerZ => ImuGroup::VerticalAcceleration,
        }
    }

    /// Its signals, in the classifier's order.
    pub fn signals(self) -> &'static [ImuSignal] {
        match self {
            ImuGroup::Angles => &[ImuSignal::AngleX, ImuSignal::AngleY],
            ImuGroup::Rates => &[ImuSignal::GyroscopeX, ImuSignal::GyroscopeY],
            ImuGroup::HorizontalAcceleration => &[ImuSignal::AccelerometerX, ImuSignal::AccelerometerY],
            ImuGroup::VerticalAcceleration => &[ImuSignal::AccelerometerZ],
        }
    }

    /// What the group is, in words.
    pub fn label(self) -> &'static str {
        match self {
            ImuGroup::Angles => "torso angles",
            ImuGroup::Rates => "angular rates",
            ImuGroup::HorizontalAcceleration => "acceleration x/y",
            ImuGroup::VerticalAcceleration => "acceleration z",
        }
    }

    /// The unit the panel shows.
    pub fn unit(self) -> &'static str {
        match self {
            ImuGroup::Angles => "°",
            ImuGroup::Rates => "°/s",
            ImuGroup::HorizontalAcceleration | ImuGroup::VerticalAcceleration => "m/s²",
        }
    }

    /// The fixed vertical scale, in [`ImuGroup::unit`]: wide enough for a walk's sway and a push, so
    /// noise never fills the chart; values beyond it are drawn at its edge and marked off scale.
    pub fn range(self) -> [f64; 2] {
        match self {
            ImuGroup::Angles => [-20.0, 20.0],
            ImuGroup::Rates => [-120.0, 120.0],
            ImuGroup::HorizontalAcceleration => [-5.0, 5.0],
            ImuGroup::VerticalAcceleration => [-15.0, -5.0],
        }
    }

    /// A stored SI value in the panel's unit.
    pub fn display(self, value: f32) -> f64 {
        match self {
            ImuGroup::Angles | ImuGroup::Rates => f64::from(value).to_degrees(),
            ImuGroup::HorizontalAcceleration | ImuGroup::VerticalAcceleration => f64::from(value),
        }
    }
}

/// A reading was not finite, so none of its signals were recorded.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("IMU reading rejected: {signal} is {value}, not a finite number")]
pub struct NonFiniteImu {
    /// The first signal found not finite.
    pub signal: &'static str,
    /// Its value.
    pub value: f32,
}

/// The newest [`IMU_HISTORY_CAPACITY`] samples of each classifier signal.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ImuHistory {
    signals: [Ring<f32, IMU_HISTORY_CAPACITY>; 7],
}

impl ImuHistory {
    /// Record one reading. A reading with any non-finite signal is refused whole, so the seven
    /// histories stay aligned sample for sample.
    pub fn push(&mut self, imu: &Imu) -> Result<(), NonFiniteImu> {
        for signal in ImuSignal::ALL {
            let value = signal.read(imu);
            if !value.is_finite() {
                return Err(NonFiniteImu {
                    signal: signal.label(),
                    value,
                });
            }
        }
        for signal in ImuSignal::ALL {
            self.signals[signal.index()].push(signal.read(imu));
        }
        Ok(())
    }

    /// One signal's history, oldest first.
    pub fn signal(&self, signal: ImuSignal) -> &Ring<f32, IMU_HISTORY_CAPACITY> {
        &self.signals[signal.index()]
    }

    /// Forget everything (e.g. after a seek in review).
    pub fn clear(&mut self) {
        for ring in &mut self.signals {
            ring.clear();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::{TorsoAngles, Vector3};

    fn reading(pitch: f32) -> Imu {
        Imu {
            accelerometer: Vector3::new(0.1, 0.2, -9.8),
            gyroscope: Vector3::new(0.3, 0.4, 0.5),
            angles: TorsoAngles { roll: 0.05, pitch },
        }
    }

    #[test]
    fn records_each_signal_from_its_own_field() {
        let mut history = ImuHistory::default();
        assert_eq!(history.push(&reading(0.2)), Ok(()));
        let latest: Vec<f32> = ImuSignal::ALL
            .iter()
            .filter_map(|signal| history.signal(*signal).latest())
            .collect();
        assert_eq!(latest, vec![0.05, 0.2, 0.3, 0.4, 0.1, 0.2, -9.8]);
    }

    #[test]
    fn refuses_a_reading_with_nan_and_keeps_signals_aligned() {
        let mut history = ImuHistory::default();
        let error = history.push(&reading(f32::NAN));
        assert!(matches!(error, Err(NonFiniteImu { signal: "AngY", .. })));
        assert!(history.signal(ImuSignal::AngleX).is_empty());
        assert!(error.map_err(|e| e.to_string()).unwrap_err().contains("AngY"));
    }

    #[test]
    fn groups_cover_every_signal_once_and_show_angles_in_degrees() {
        let mut covered: Vec<ImuSignal> = Vec::new();
        for signal in ImuSignal::ALL {
            let group = ImuGroup::of(signal);
            assert!(group.signals().contains(&signal), "{signal:?}");
            if group.signals()[0] == signal {
                covered.extend(group.signals());
            }
        }
        assert_eq!(covered, ImuSignal::ALL.to_vec());
        assert!((ImuGroup::Angles.display(0.1) - 5.729_577_951).abs() < 1e-6);
        assert_eq!(ImuGroup::VerticalAcceleration.display(-9.8) as f32, -9.8);
        let [low, high] = ImuGroup::VerticalAcceleration.range();
        assert!(low < -9.8 && -9.8 < high);
    }

    #[test]
    fn next_cycles_through_all_seven() {
        let mut signal = ImuSignal::AngleX;
        for _ in 0..7 {
            signal = signal.next();
        }
        assert_eq!(signal, ImuSignal::AngleX);
        assert_eq!(ImuSignal::AccelerometerZ.next(), ImuSignal::AngleX);
    }
}
