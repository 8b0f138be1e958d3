//! The JSON form of enums that carry data: `{"kind": "Variant", "Variant": content}`, so a field's path
//! (`command.SwitchGait.tag`) means the same thing in every message and Foxglove can plot it. Serde's
//! default (externally tagged) form is a bare string for some variants and an object for others, which
//! no single JSON-schema type describes.
//!
//! Only human-readable formats (JSON) get this form. The wire's postcard encoding is unchanged: each enum
//! keeps serde's derived code (`#[serde(remote = "Self")]` makes it an inherent function) and the trait
//! impls [`log_tagged_enum!`](crate::log_tagged_enum) writes call it directly when the format is not human-readable. Reading
//! accepts both the tagged form and serde's default form, so JSON written before still reads.

use serde_json::Map;

/// The key naming the variant.
pub const KIND: &str = "kind";

/// The JSON value type, for [`log_tagged_enum!`](crate::log_tagged_enum) in crates that do not depend on `serde_json`.
pub use serde_json::Value;

/// Serde's default JSON form of an enum value → the tagged form. A newtype variant whose content is
/// `null` (`Some(None)`-like) is written without its content key: absent, like every other empty optional.
pub fn tag(value: Value) -> Value {
    match value {
        Value::String(variant) => {
            let mut object = Map::new();
            object.insert(KIND.to_owned(), Value::String(variant));
            Value::Object(object)
        }
        Value::Object(object) if object.len() == 1 => {
            let mut tagged = Map::new();
            for (variant, content) in object {
                tagged.insert(KIND.to_owned(), Value::String(variant.clone()));
                if !content.is_null() {
                    tagged.insert(variant, content);
                }
            }
            Value::Object(tagged)
        }
        other => other,
    }
}

/// The tagged form → serde's default forms to try, in order: `"Variant"` (a unit variant) and, when the
/// content key is absent, `{"Variant": null}` (a newtype variant of an empty optional). Anything else is
/// passed through unchanged (serde's default form, as older files have it).
pub fn untag(value: Value) -> Vec<Value> {
    let Value::Object(mut object) = value else {
        return vec![value];
    };
    let Some(Value::String(variant)) = object.get(KIND).cloned() else {
        return vec![Value::Object(object)];
    };
    match object.remove(&variant) {
        Some(content) => {
            let mut external = Map::new();
            external.insert(variant, content);
            vec![Value::Object(external)]
        }
        None => {
            let mut newtype = Map::new();
            newtype.insert(variant.clone(), Value::Null);
            vec![Value::String(variant), Value::Object(newtype)]
        }
    }
}

/// Decode `value` (tagged or default form) with serde's derived deserializer `derived`.
pub fn decode<T, E: serde::de::Error>(
    value: Value,
    derived: impl Fn(Value) -> Result<T, serde_json::Error>,
) -> Result<T, E> {
    let mut last = None;
    for candidate in untag(value) {
        match derived(candidate) {
            Ok(decoded) => return Ok(decoded),
            Err(error) => last = Some(error),
        }
    }
    Err(E::custom(
        last.map_or_else(|| "no value".to_owned(), |error| error.to_string()),
    ))
}

/// Encode with serde's derived serializer `derived` into the tagged form.
pub fn encode<S: serde::Serializer>(
    serializer: S,
    derived: impl FnOnce(serde_json::value::Serializer) -> Result<Value, serde_json::Error>,
) -> Result<S::Ok, S::Error> {
    let value = derived(serde_json::value::Serializer).map_err(serde::ser::Error::custom)?;
    serde::Serialize::serialize(&tag(value), serializer)
}

/// `Serialize` and `Deserialize` for an enum derived with `#[serde(remote = "Self")]`: serde's derived
/// code for compact formats (the wire), the tagged form for JSON.
#[macro_export]
macro_rules! log_tagged_enum {
    ($($enum:ty),* $(,)?) => {$(
        impl serde::Serialize for $enum {
            fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
                if serializer.is_human_readable() {
                    $crate::log_form::encode(serializer, |json| <$enum>::serialize(self, json))
                } else {
                    <$enum>::serialize(self, serializer)
                }
            }
        }

        impl<'de> serde::Deserialize<'de> for $enum {
            fn deserialize<D: serde::Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
                if deserializer.is_human_readable() {
                    let value = <$crate::log_form::Value as serde::Deserialize>::deserialize(deserializer)?;
                    $crate::log_form::decode(value, <$enum>::deserialize)
                } else {
                    <$enum>::deserialize(deserializer)
                }
            }
        }
    )*};
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tagging_round_trips_unit_newtype_struct_and_empty_newtype_variants() {
        let cases = [
            serde_json::json!("Arm"),
            serde_json::json!({"SwitchGait": {"tag": "Flat"}}),
            serde_json::json!({"Invalid": "bad"}),
        ];
        for case in cases {
            let tagged = tag(case.clone());
            assert!(tagged["kind"].is_string(), "{tagged}");
            assert_eq!(untag(tagged)[0], case);
        }
        let empty = tag(serde_json::json!({"LabelTerrain": null}));
        assert_eq!(empty, serde_json::json!({"kind": "LabelTerrain"}));
        assert_eq!(untag(empty)[1], serde_json::json!({"LabelTerrain": null}));
    }
}
