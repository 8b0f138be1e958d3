//! Versioned calibration files: one JSON envelope for every kind, atomic writes, and errors that name the
//! file, the field and the value.
//!
//! Every file is `{"kind": "...", "version": N, "content": {...}}`. The kind and version are checked before
//! the content is parsed, so an old or foreign file is refused with a reason instead of a confusing field
//! error. Writes go to a temporary file in the same directory which is synced and renamed over the target,
//! so a crash leaves either the old file or the new one, never half of each; the previous file is kept as
//! `NAME.bak`.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use serde::Serialize;
use serde::de::DeserializeOwned;

/// Why a calibration file could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The file could not be read or written.
    #[error("{path}: {operation} failed: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What was being done.
        operation: &'static str,
        /// The system error.
        source: std::io::Error,
    },
    /// The file is not valid JSON, or a field has the wrong type or an unknown name.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// serde's description, which names the field and the position.
        message: String,
    },
    /// The file holds another kind of calibration.
    #[error("{path}: field `kind` is {found:?}, expected {expected:?}")]
    WrongKind {
        /// The file.
        path: PathBuf,
        /// The kind in the file.
        found: String,
        /// The kind asked for.
        expected: &'static str,
    },
    /// The file was written by a different format version.
    #[error("{path}: field `version` is {found}, this build reads version {expected}")]
    WrongVersion {
        /// The file.
        path: PathBuf,
        /// The version in the file.
        found: u32,
        /// The version this build reads.
        expected: u32,
    },
    /// The content parsed but breaks a rule (a range, a shape, a NaN).
    #[error("{path}: field `{field}` {problem}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// The field, as a dotted path.
        field: String,
        /// What is wrong with its value.
        problem: String,
    },
}

/// A calibration kind: its name in the envelope and its format version.
pub trait Versioned: Serialize + DeserializeOwned {
    /// The `kind` string in the envelope.
    const KIND: &'static str;
    /// The format version this build reads and writes.
    const VERSION: u32;

    /// Check rules that the types alone cannot express. Returns the dotted field path and the problem.
    fn validate(&self) -> Result<(), (String, String)> {
        Ok(())
    }
}

#[derive(Serialize)]
struct EnvelopeOut<'a, T> {
    kind: &'static str,
    version: u32,
    content: &'a T,
}

#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct EnvelopeIn {
    kind: String,
    version: u32,
    content: serde_json::Value,
}

/// Parse a calibration file's bytes. `path` is only used to name the file in errors.
pub fn parse<T: Versioned>(path: &Path, bytes: &[u8]) -> Result<T, FileError> {
    let parse_error = |error: serde_json::Error| FileError::Parse {
        path: path.to_owned(),
        message: error.to_string(),
    };
    let envelope: EnvelopeIn = serde_json::from_slice(bytes).map_err(parse_error)?;
    if envelope.kind != T::KIND {
        return Err(FileError::WrongKind {
            path: path.to_owned(),
            found: envelope.kind,
            expected: T::KIND,
        });
    }
    if envelope.version != T::VERSION {
        return Err(FileError::WrongVersion {
            path: path.to_owned(),
            found: envelope.version,
            expected: T::VERSION,
        });
    }
    let content: T = serde_json::from_value(envelope.content).map_err(|error| FileError::Parse {
        path: path.to_owned(),
        message: format!("in `content`: {error}"),
    })?;
    content
        .validate()
        .map_err(|(field, problem)| FileError::Invalid {
            path: path.to_owned(),
            field,
            problem,
        })?;
    Ok(content)
}

/// Read and validate a calibration file.
pub fn load<T: Versioned>(path: &Path) -> Result<T, FileError> {
    let bytes = fs::read(path).map_err(|source| FileError::Io {
        path: path.to_owned(),
        operation: "read",
        source,
    })?;
    parse(path, &bytes)
}

/// Serialise a calibration value into its envelope.
pub fn to_bytes<T: Versioned>(value: &T) -> Result<Vec<u8>, serde_json::Error> {
    let mut bytes = serde_json::to_vec_pretty(&EnvelopeOut {
        kind: T::KIND,
        version: T::VERSION,
        content: value,
    })?;
    bytes.push(b'\n');
    Ok(bytes)
}

/// Validate and write a calibration file atomically, keeping the previous one as `NAME.bak`.
pub fn save<T: Versioned>(path: &Path, value: &T) -> Result<(), FileError> {
    value.validate().map_err(|(field, problem)| FileError::Invalid {
        path: path.to_owned(),
        field,
        problem,
    })?;
    let bytes = to_bytes(value).map_err(|error| FileError::Parse {
        path: path.to_owned(),
        message: error.to_string(),
    })?;
    write_atomic(path, &bytes)
}

/// Write `bytes` to `path` so that a crash leaves the old or the new content, never a mix. The previous
/// file, if any, is kept as `NAME.bak`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let io = |operation: &'static str| {
        move |source| FileError::Io {
            path: path.to_owned(),
            operation,
            source,
        }
    };
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        fs::create_dir_all(parent).map_err(io("create directory"))?;
    }
    let mut temporary = path.as_os_str().to_owned();
    temporary.push(".tmp");
    let temporary = PathBuf::from(temporary);
    {
        let mut file = fs::File::create(&temporary).map_err(io("create temporary file"))?;
        file.write_all(bytes).map_err(io("write"))?;
        file.sync_all().map_err(io("sync"))?;
    }
    if path.exists() {
        let mut backup = path.as_os_str().to_owned();
        backup.push(".bak");
        fs::copy(path, PathBuf::from(backup)).map_err(io("back up"))?;
    }
    fs::rename(&temporary, path).map_err(io("rename into place"))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Debug, PartialEq, Serialize, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Example {
        gain: f64,
    }

    impl Versioned for Example {
        const KIND: &'static str = "example";
        const VERSION: u32 = 2;
        fn validate(&self) -> Result<(), (String, String)> {
            if self.gain.is_finite() {
                Ok(())
            } else {
                Err(("gain".into(), format!("is {}", self.gain)))
            }
        }
    }

    #[test]
    fn round_trips_and_keeps_a_backup() {
        let dir = std::env::temp_dir().join(format!("calibration-file-{}", std::process::id()));
        let path = dir.join("example.json");
        save(&path, &Example { gain: 1.5 }).unwrap();
        save(&path, &Example { gain: 2.5 }).unwrap();
        assert_eq!(load::<Example>(&path).unwrap(), Example { gain: 2.5 });
        let backup: Example = load(&dir.join("example.json.bak")).unwrap();
        assert_eq!(backup, Example { gain: 1.5 });
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn errors_name_the_file_and_the_field() {
        let path = Path::new("calibration/example.json");
        let wrong_version = parse::<Example>(path, br#"{"kind":"example","version":1,"content":{"gain":1}}"#);
        assert!(wrong_version.unwrap_err().to_string().contains("`version` is 1"));
        let unknown = parse::<Example>(path, br#"{"kind":"example","version":2,"content":{"gian":1}}"#);
        let message = unknown.unwrap_err().to_string();
        assert!(
            message.contains("calibration/example.json") && message.contains("gian"),
            "{message}"
        );
        let kind = parse::<Example>(path, br#"{"kind":"other","version":2,"content":{}}"#);
        assert!(kind.unwrap_err().to_string().contains("\"other\""));
        assert!(parse::<Example>(path, b"\x00garbage").is_err());
    }
}
