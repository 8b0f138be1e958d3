//! The LoLA actuator message (client → robot): joint targets, stiffness, LEDs and the sonar enable flags.
//! Every key is optional on the wire; the agent sends `Position` and `Stiffness` every cycle, and the
//! simulator's LoLA server decodes whatever subset a client sends.

use serde::{Deserialize, Serialize};

use crate::body::Actuation;
use crate::joints::{JOINT_COUNT, Joints};

use super::error::{Location, LolaError};
use super::fields::{booleans, check_finite, expect_end, floats, store};
use super::reader::Reader;
use super::writer;

/// Size of an actuator message carrying all [`ACTUATOR_KEYS`].
pub const FULL_ACTUATOR_MESSAGE_SIZE: usize = 786;

/// The actuator keys, in the order [`encode_actuator_message`] writes them.
pub const ACTUATOR_KEYS: [&str; 11] = [
    "Position",
    "Stiffness",
    "Chest",
    "LFoot",
    "RFoot",
    "LEar",
    "REar",
    "LEye",
    "REye",
    "Skull",
    "Sonar",
];

/// One RGB LED, each channel 0..1.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct Rgb {
    pub red: f32,
    pub green: f32,
    pub blue: f32,
}

impl Rgb {
    fn to_array(self) -> [f32; 3] {
        [self.red, self.green, self.blue]
    }

    fn from_array([red, green, blue]: [f32; 3]) -> Self {
        Rgb { red, green, blue }
    }
}

/// One eye's 8 segments, sent by LoLA as 8 red, then 8 green, then 8 blue intensities (0..1).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct EyeLeds {
    pub red: [f32; 8],
    pub green: [f32; 8],
    pub blue: [f32; 8],
}

impl EyeLeds {
    fn to_array(self) -> [f32; 24] {
        let mut values = [0.0; 24];
        for (index, value) in values.iter_mut().enumerate() {
            let channel = match index / 8 {
                0 => &self.red,
                1 => &self.green,
                _ => &self.blue,
            };
            *value = channel[index % 8];
        }
        values
    }

    fn from_array(values: [f32; 24]) -> Self {
        EyeLeds {
            red: std::array::from_fn(|index| values[index]),
            green: std::array::from_fn(|index| values[8 + index]),
            blue: std::array::from_fn(|index| values[16 + index]),
        }
    }
}

/// Every LED LoLA drives. Arrays are in LoLA's own segment order (the right ear's runs in reverse).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Leds {
    /// The chest button (`Chest`).
    pub chest: Rgb,
    /// Left foot (`LFoot`).
    pub left_foot: Rgb,
    /// Right foot (`RFoot`).
    pub right_foot: Rgb,
    /// Left ear's 10 blue segments (`LEar`), 0..1.
    pub left_ear: [f32; 10],
    /// Right ear's 10 blue segments (`REar`), 0..1, in LoLA's reversed order.
    pub right_ear: [f32; 10],
    /// Left eye (`LEye`).
    pub left_eye: EyeLeds,
    /// Right eye (`REye`).
    pub right_eye: EyeLeds,
    /// The 12 head-top segments (`Skull`), 0..1.
    pub skull: [f32; 12],
}

/// One actuator message. `None` leaves the key out of the message, and LoLA keeps what it had.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct ActuatorMessage {
    /// Target joint positions, rad (`Position`).
    pub position: Option<Joints<f32>>,
    /// Joint stiffness, 0..1 (`Stiffness`).
    pub stiffness: Option<Joints<f32>>,
    /// All LED keys together.
    pub leds: Option<Leds>,
    /// Sonar enable flags [left, right] (`Sonar`).
    pub sonar: Option<[bool; 2]>,
}

impl From<Actuation> for ActuatorMessage {
    fn from(actuation: Actuation) -> Self {
        ActuatorMessage {
            position: Some(actuation.position),
            stiffness: Some(actuation.stiffness),
            leds: None,
            sonar: None,
        }
    }
}

impl ActuatorMessage {
    /// Check that every value is finite. The encoder writes values unchanged (the agent's limits have
    /// already rejected NaN); a caller without such limits calls this first.
    ///
    /// # Errors
    /// [`LolaError::NonFinite`] naming the first bad key and index.
    pub fn check_finite(&self) -> Result<(), LolaError> {
        if let Some(position) = &self.position {
            check_finite(&[("Position", &position.to_lola_array())])?;
        }
        if let Some(stiffness) = &self.stiffness {
            check_finite(&[("Stiffness", &stiffness.to_lola_array())])?;
        }
        match &self.leds {
            Some(leds) => visit_led_groups(leds, |key, values| check_finite(&[(key, values)])),
            None => Ok(()),
        }
    }

    /// How many keys this message puts on the wire.
    pub fn key_count(&self) -> usize {
        usize::from(self.position.is_some())
            + usize::from(self.stiffness.is_some())
            + if self.leds.is_some() { LED_KEY_COUNT } else { 0 }
            + usize::from(self.sonar.is_some())
    }
}

/// How many keys the LEDs take.
const LED_KEY_COUNT: usize = 8;

/// Call `visit` with every LED key and its values, in [`ACTUATOR_KEYS`] order, stopping at the first error.
fn visit_led_groups(
    leds: &Leds,
    mut visit: impl FnMut(&'static str, &[f32]) -> Result<(), LolaError>,
) -> Result<(), LolaError> {
    visit("Chest", &leds.chest.to_array())?;
    visit("LFoot", &leds.left_foot.to_array())?;
    visit("RFoot", &leds.right_foot.to_array())?;
    visit("LEar", &leds.left_ear)?;
    visit("REar", &leds.right_ear)?;
    visit("LEye", &leds.left_eye.to_array())?;
    visit("REye", &leds.right_eye.to_array())?;
    visit("Skull", &leds.skull)
}

/// Encode `message` into `out`, replacing its contents (reuse one buffer and this never allocates after the
/// first cycle). Keys follow [`ACTUATOR_KEYS`] order, numbers are float32 and the sonar flags booleans; an
/// all-keys message is [`FULL_ACTUATOR_MESSAGE_SIZE`] bytes. Values are written unchanged: see
/// [`ActuatorMessage::check_finite`].
pub fn encode_actuator_message(message: &ActuatorMessage, out: &mut Vec<u8>) {
    out.clear();
    writer::map_header(out, message.key_count());
    if let Some(position) = &message.position {
        writer::float32_entry(out, "Position", &position.to_lola_array());
    }
    if let Some(stiffness) = &message.stiffness {
        writer::float32_entry(out, "Stiffness", &stiffness.to_lola_array());
    }
    if let Some(leds) = &message.leds {
        // Writing into a Vec cannot fail, so the visitor's result is always Ok.
        let _always_ok = visit_led_groups(leds, |key, values| {
            writer::float32_entry(out, key, values);
            Ok(())
        });
    }
    if let Some(sonar) = message.sonar {
        writer::string(out, "Sonar");
        writer::array_header(out, sonar.len());
        for flag in sonar {
            writer::boolean(out, flag);
        }
    }
}

/// The LED keys' values, as far as read.
#[derive(Default)]
struct LedFields {
    chest: Option<[f32; 3]>,
    left_foot: Option<[f32; 3]>,
    right_foot: Option<[f32; 3]>,
    left_ear: Option<[f32; 10]>,
    right_ear: Option<[f32; 10]>,
    left_eye: Option<[f32; 24]>,
    right_eye: Option<[f32; 24]>,
    skull: Option<[f32; 12]>,
}

impl LedFields {
    fn any(&self) -> bool {
        self.chest.is_some()
            || self.left_foot.is_some()
            || self.right_foot.is_some()
            || self.left_ear.is_some()
            || self.right_ear.is_some()
            || self.left_eye.is_some()
            || self.right_eye.is_some()
            || self.skull.is_some()
    }

    /// The LEDs, with the groups the message left out switched off.
    fn into_leds(self) -> Option<Leds> {
        if !self.any() {
            return None;
        }
        Some(Leds {
            chest: Rgb::from_array(self.chest.unwrap_or_default()),
            left_foot: Rgb::from_array(self.left_foot.unwrap_or_default()),
            right_foot: Rgb::from_array(self.right_foot.unwrap_or_default()),
            left_ear: self.left_ear.unwrap_or_default(),
            right_ear: self.right_ear.unwrap_or_default(),
            left_eye: EyeLeds::from_array(self.left_eye.unwrap_or([0.0; 24])),
            right_eye: EyeLeds::from_array(self.right_eye.unwrap_or([0.0; 24])),
            skull: self.skull.unwrap_or_default(),
        })
    }
}

/// Decode one actuator message carrying any subset of [`ACTUATOR_KEYS`], in any order. If only some LED
/// keys are present, the others decode as off.
///
/// # Errors
/// An unknown or repeated key, a wrong array length or marker, NaN or infinity (naming key and index), or
/// bytes after the map (split a byte stream first with [`super::complete_message_length`]).
pub fn decode_actuator_message(bytes: &[u8]) -> Result<ActuatorMessage, LolaError> {
    let mut reader = Reader::new(bytes);
    let mut position: Option<[f32; JOINT_COUNT]> = None;
    let mut stiffness: Option<[f32; JOINT_COUNT]> = None;
    let mut sonar = None;
    let mut leds = LedFields::default();
    let entries = reader.map_len(Location::TopLevel)?;
    for entry in 0..entries {
        let reader = &mut reader;
        match reader.string_bytes(Location::MapKey { entry })? {
            b"Position" => store(&mut position, "Position", || floats(reader, "Position")),
            b"Stiffness" => store(&mut stiffness, "Stiffness", || floats(reader, "Stiffness")),
            b"Chest" => store(&mut leds.chest, "Chest", || floats(reader, "Chest")),
            b"LFoot" => store(&mut leds.left_foot, "LFoot", || floats(reader, "LFoot")),
            b"RFoot" => store(&mut leds.right_foot, "RFoot", || floats(reader, "RFoot")),
            b"LEar" => store(&mut leds.left_ear, "LEar", || floats(reader, "LEar")),
            b"REar" => store(&mut leds.right_ear, "REar", || floats(reader, "REar")),
            b"LEye" => store(&mut leds.left_eye, "LEye", || floats(reader, "LEye")),
            b"REye" => store(&mut leds.right_eye, "REye", || floats(reader, "REye")),
            b"Skull" => store(&mut leds.skull, "Skull", || floats(reader, "Skull")),
            b"Sonar" => store(&mut sonar, "Sonar", || booleans(reader, "Sonar")),
            // A misspelt key would otherwise be silently dropped, and the robot would keep its old value.
            unknown => Err(LolaError::UnknownKey {
                key: String::from_utf8_lossy(unknown).into_owned(),
            }),
        }?;
    }
    expect_end(&reader)?;
    Ok(ActuatorMessage {
        position: position.map(Joints::from_lola_array),
        stiffness: stiffness.map(Joints::from_lola_array),
        leds: leds.into_leds(),
        sonar,
    })
}
