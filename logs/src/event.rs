//! Human-readable events (operator actions, falls, emergency stops) in Foxglove's well-known `foxglove.Log`
//! shape, so Foxglove's log panel shows them without plugins and `logs info` can list them.

use std::borrow::Cow;

use schemars::{JsonSchema, Schema, SchemaGenerator, json_schema};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Severity, with Foxglove's numeric values (`foxglove.LogLevel`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum LogLevel {
    /// 0: unknown.
    Unknown,
    /// 1: debugging detail.
    Debug,
    /// 2: normal operation, e.g. "gait switched to slope".
    Info,
    /// 3: something the operator should notice, e.g. a dropped-message count.
    Warning,
    /// 4: something failed, e.g. a fall or an emergency stop.
    Error,
    /// 5: the session cannot go on.
    Fatal,
}

impl LogLevel {
    /// Foxglove's number for this level.
    pub fn number(self) -> u8 {
        match self {
            LogLevel::Unknown => 0,
            LogLevel::Debug => 1,
            LogLevel::Info => 2,
            LogLevel::Warning => 3,
            LogLevel::Error => 4,
            LogLevel::Fatal => 5,
        }
    }

    /// The level with Foxglove's number, or `Unknown`.
    pub fn from_number(number: u64) -> Self {
        match number {
            1 => LogLevel::Debug,
            2 => LogLevel::Info,
            3 => LogLevel::Warning,
            4 => LogLevel::Error,
            5 => LogLevel::Fatal,
            _ => LogLevel::Unknown,
        }
    }

    /// Upper-case name as Foxglove shows it.
    pub fn label(self) -> &'static str {
        match self {
            LogLevel::Unknown => "UNKNOWN",
            LogLevel::Debug => "DEBUG",
            LogLevel::Info => "INFO",
            LogLevel::Warning => "WARNING",
            LogLevel::Error => "ERROR",
            LogLevel::Fatal => "FATAL",
        }
    }
}

impl Serialize for LogLevel {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_u8(self.number())
    }
}

impl<'de> Deserialize<'de> for LogLevel {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        u64::deserialize(deserializer).map(LogLevel::from_number)
    }
}

/// Seconds and nanoseconds, Foxglove's `time`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct FoxgloveTime {
    /// Whole seconds since the Unix epoch.
    pub sec: u64,
    /// Nanoseconds within the second, 0..1e9.
    pub nsec: u32,
}

impl FoxgloveTime {
    /// Split Unix nanoseconds.
    pub fn from_unix_ns(unix_ns: u64) -> Self {
        FoxgloveTime {
            sec: unix_ns / 1_000_000_000,
            nsec: u32::try_from(unix_ns % 1_000_000_000).unwrap_or(0),
        }
    }

    /// Join into Unix nanoseconds.
    pub fn unix_ns(self) -> u64 {
        self.sec
            .saturating_mul(1_000_000_000)
            .saturating_add(u64::from(self.nsec))
    }
}

/// One human-readable event, recorded on a `foxglove.Log` topic (by convention `/events`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LogEvent {
    /// When it happened, station clock.
    pub timestamp: FoxgloveTime,
    /// Severity.
    pub level: LogLevel,
    /// What happened, for a person.
    pub message: String,
    /// Who says so, e.g. `operator`, `agent`, `recorder`.
    pub name: String,
    /// Source file, if any (empty for runtime events).
    pub file: String,
    /// Source line, 0 if none.
    pub line: u32,
}

impl LogEvent {
    /// An event at `unix_ns` from `name`.
    pub fn new(unix_ns: u64, level: LogLevel, name: impl Into<String>, message: impl Into<String>) -> Self {
        LogEvent {
            timestamp: FoxgloveTime::from_unix_ns(unix_ns),
            level,
            message: message.into(),
            name: name.into(),
            file: String::new(),
            line: 0,
        }
    }
}

impl JsonSchema for LogEvent {
    fn schema_name() -> Cow<'static, str> {
        Cow::Borrowed("foxglove.Log")
    }

    // Foxglove recognises the schema by name and expects exactly these fields; deriving would name the
    // schema after the Rust type and describe the level as a string.
    fn json_schema(_generator: &mut SchemaGenerator) -> Schema {
        json_schema!({
            "title": "foxglove.Log",
            "description": "A log message",
            "type": "object",
            "properties": {
                "timestamp": {
                    "type": "object",
                    "title": "time",
                    "properties": {
                        "sec": {"type": "integer", "minimum": 0},
                        "nsec": {"type": "integer", "minimum": 0, "maximum": 999_999_999}
                    },
                    "required": ["sec", "nsec"],
                    "description": "Timestamp of log message"
                },
                "level": {
                    "title": "foxglove.LogLevel",
                    "description": "Log level",
                    "oneOf": [
                        {"title": "UNKNOWN", "const": 0},
                        {"title": "DEBUG", "const": 1},
                        {"title": "INFO", "const": 2},
                        {"title": "WARNING", "const": 3},
                        {"title": "ERROR", "const": 4},
                        {"title": "FATAL", "const": 5}
                    ]
                },
                "message": {"type": "string", "description": "Log message"},
                "name": {"type": "string", "description": "Process or node name"},
                "file": {"type": "string", "description": "Filename"},
                "line": {"type": "integer", "minimum": 0, "description": "Line number in the file"}
            },
            "required": ["timestamp", "level", "message", "name", "file", "line"]
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_event_serializes_in_foxglove_shape_and_reads_back() {
        let event = LogEvent::new(1_767_225_601_500_000_000, LogLevel::Error, "agent", "fall");
        let json = serde_json::to_value(&event).expect("serialize");
        assert_eq!(json["level"], 4);
        assert_eq!(json["timestamp"]["sec"], 1_767_225_601_u64);
        assert_eq!(json["timestamp"]["nsec"], 500_000_000);
        let back: LogEvent = serde_json::from_value(json).expect("deserialize");
        assert_eq!(back, event);
        assert_eq!(back.timestamp.unix_ns(), 1_767_225_601_500_000_000);
    }

    #[test]
    fn the_schema_is_named_foxglove_log() {
        let schema = schemars::schema_for!(LogEvent);
        assert_eq!(schema.as_value()["title"], "foxglove.Log");
        assert_eq!(LogEvent::schema_name(), "foxglove.Log");
    }
}
