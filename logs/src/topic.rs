//! Typed topics: a name plus the Rust type of its messages, whose JSON schema is registered on first use.

use std::borrow::Cow;
use std::marker::PhantomData;
use std::sync::Arc;

use schemars::JsonSchema;
use serde::Serialize;

/// What the recorder thread needs to know about a topic to register its channel and schema.
#[derive(Debug)]
pub(crate) struct TopicInfo {
    pub(crate) name: Cow<'static, str>,
    pub(crate) schema_name: Cow<'static, str>,
    /// Generates the JSON schema; called once, on the recorder thread, when the topic is first used.
    pub(crate) schema: fn() -> Vec<u8>,
    /// Whether the last message is repeated at the start of every new part of a split session.
    pub(crate) latched: bool,
}

/// A topic carrying messages of type `T`, JSON-encoded with a JSON schema generated from `T`.
///
/// Creating one is cheap and touches no file; the channel and schema are written the first time a message
/// is recorded on it. Two topics of the same name must have the same type.
#[derive(Debug)]
pub struct Topic<T> {
    pub(crate) info: Arc<TopicInfo>,
    message_type: PhantomData<fn(&T)>,
}

impl<T> Clone for Topic<T> {
    fn clone(&self) -> Self {
        Topic {
            info: Arc::clone(&self.info),
            message_type: PhantomData,
        }
    }
}

impl<T: Serialize + JsonSchema> Topic<T> {
    /// A topic named `name` (e.g. `/robot/sensors`), schema named after `T`.
    pub fn new(name: impl Into<Cow<'static, str>>) -> Self {
        Topic {
            info: Arc::new(TopicInfo {
                name: name.into(),
                schema_name: T::schema_name(),
                schema: schema_json::<T>,
                latched: false,
            }),
            message_type: PhantomData,
        }
    }

    /// A topic whose last message is written again at the start of every new part when a long session
    /// is split (a robot description, a configuration sent once): a part opened alone, in Foxglove or in
    /// review, still has it. The repeat carries the time the part starts, so the part's timeline does not
    /// reach back before it.
    pub fn latched(name: impl Into<Cow<'static, str>>) -> Self {
        let mut topic = Topic::new(name);
        if let Some(info) = Arc::get_mut(&mut topic.info) {
            info.latched = true;
        }
        topic
    }

    /// The topic's name.
    pub fn name(&self) -> &str {
        &self.info.name
    }

    /// The schema's name as written in the file.
    pub fn schema_name(&self) -> &str {
        &self.info.schema_name
    }
}

/// `T`'s schema in the subset Foxglove reads ([`crate::schema::foxglove_schema`]).
fn schema_json<T: JsonSchema>() -> Vec<u8> {
    let generated = schemars::schema_for!(T);
    serde_json::to_vec(&crate::schema::foxglove_schema(generated.as_value()))
        .unwrap_or_else(|_| b"{}".to_vec())
}

/// Append `message` as JSON to `data` in the form its schema describes: empty optionals absent
/// ([`crate::schema::strip_nulls`]). Messages without a `null` (most, while walking) are written in one
/// pass; the others are rewritten once more without their nulls.
pub(crate) fn encode<T: Serialize>(message: &T, data: &mut Vec<u8>) -> Result<(), serde_json::Error> {
    let start = data.len();
    serde_json::to_writer(&mut *data, message)?;
    if !data[start..].windows(4).any(|window| window == b"null") {
        return Ok(());
    }
    let mut value: serde_json::Value = serde_json::from_slice(&data[start..])?;
    crate::schema::strip_nulls(&mut value);
    data.truncate(start);
    serde_json::to_writer(&mut *data, &value)
}

#[cfg(test)]
mod tests {
    use super::*;
    use protocol::SensorFrame;

    #[test]
    fn a_topic_carries_its_name_and_a_schema_of_its_type() {
        let topic = Topic::<SensorFrame>::new("/robot/sensors");
        assert_eq!(topic.name(), "/robot/sensors");
        assert_eq!(topic.schema_name(), "SensorFrame");
        let schema: serde_json::Value =
            serde_json::from_slice(&(topic.info.schema)()).expect("schema is JSON");
        assert!(schema["properties"]["imu"].is_object(), "{schema}");
    }
}
