//! Which evdev axis of each known device is the pad frame's X, Y and Z.

use serde::{Deserialize, Serialize};

/// evdev absolute-axis codes used by the motion devices.
const ABS_X: u16 = 0x00;
const ABS_Y: u16 = 0x01;
const ABS_Z: u16 = 0x02;
const ABS_RX: u16 = 0x03;
const ABS_RY: u16 = 0x04;
const ABS_RZ: u16 = 0x05;

/// One pad-frame axis: the evdev code it is read from and whether the device counts it the other way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct AxisSource {
    /// evdev `EV_ABS` code.
    pub code: u16,
    /// The device's positive direction is the pad frame's negative.
    pub negate: bool,
}

/// How a device's accelerometer axes map onto the pad frame (X right, Y forward, Z up).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct MotionAxes {
    /// Pad X (right).
    pub x: AxisSource,
    /// Pad Y (forward).
    pub y: AxisSource,
    /// Pad Z (up).
    pub z: AxisSource,
}

const fn axis(code: u16, negate: bool) -> AxisSource {
    AxisSource { code, negate }
}

/// The motion devices this station knows, recognised by their evdev name.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum MotionDevice {
    /// A DualSense or DualShock 4 "Motion Sensors" device (hid-playstation / hid-sony): one for the whole
    /// pad, so it drives both handles.
    PlayStation,
    /// A Wii Remote's accelerometer (hid-wiimote): the right handle, as in the paper.
    WiiRemote,
    /// A Nunchuk extension (hid-wiimote): the left handle.
    Nunchuk,
}

impl MotionDevice {
    /// The device kind for an evdev device name, if it is a motion device we know.
    pub fn recognise(name: &str) -> Option<Self> {
        if name.contains("Nunchuk") {
            Some(MotionDevice::Nunchuk)
        } else if name.contains("Wii Remote Accelerometer") {
            Some(MotionDevice::WiiRemote)
        } else if name.contains("Motion Sensors") {
            Some(MotionDevice::PlayStation)
        } else {
            None
        }
    }

    /// The axis mapping for this device.
    ///
    /// PlayStation pads lying flat read +1 g on ABS_Y and report ABS_Z towards the operator, so up is +Y and
    /// forward is −Z. The hid-wiimote accelerometers report on ABS_RX/RY/RZ with X to the left, Y along the
    /// pointing direction and Z up. Both mappings follow the drivers' sources and the recorded fixtures;
    /// confirm them with a real pad before trusting a sign **(verify)** — the `negate` flags are the knobs.
    pub fn axes(self) -> MotionAxes {
        match self {
            MotionDevice::PlayStation => MotionAxes {
                x: axis(ABS_X, false),
                y: axis(ABS_Z, true),
                z: axis(ABS_Y, false),
            },
            MotionDevice::WiiRemote | MotionDevice::Nunchuk => MotionAxes {
                x: axis(ABS_RX, true),
                y: axis(ABS_RY, false),
                z: axis(ABS_RZ, false),
            },
        }
    }
}
