//! The UI's part of `station.toml` (`~/.config/nao-station/station.toml` on Linux, via `directories`):
//! a version and a `[keys]` table. A bad file never stops the station: [`load_bindings_or_default`]
//! returns the defaults with a message naming the file, the field and the value.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::keys::{KeyBindingError, KeyBindings, KeyPress};

/// The config file version this station reads.
pub const CONFIG_VERSION: u32 = 1;

/// The file name inside the config directory.
pub const CONFIG_FILE_NAME: &str = "station.toml";

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct StationConfigFile {
    version: u32,
    // Field names are checked against `KeyBindings` below, which gives a better message than serde's list.
    #[serde(default)]
    keys: BTreeMap<String, String>,
}

/// Why the config file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ConfigError {
    /// The file exists but could not be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's reason.
        source: std::io::Error,
    },
    /// Not valid TOML, or a field that does not exist, or a value of the wrong type.
    #[error("{path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The parser's message, with line, column and field.
        message: String,
    },
    /// A version this station does not read.
    #[error("{path}: version = {found} is not supported (this station reads version {CONFIG_VERSION})")]
    Version {
        /// The file.
        path: PathBuf,
        /// The version in the file.
        found: u32,
    },
    /// A `[keys]` entry that names no action.
    #[error("{path}: keys.{field} is not an action; the actions are: {known}")]
    UnknownAction {
        /// The file.
        path: PathBuf,
        /// The field.
        field: String,
        /// The valid field names.
        known: String,
    },
    /// A `[keys]` value that is not a key.
    #[error("{path}: keys.{field}: {reason}")]
    BadKey {
        /// The file.
        path: PathBuf,
        /// The field.
        field: String,
        /// What is wrong with the value (it quotes the value).
        reason: String,
    },
    /// Keys that parse but conflict.
    #[error("{path}: {source}")]
    Conflict {
        /// The file.
        path: PathBuf,
        /// The conflict.
        source: KeyBindingError,
    },
}

/// Bindings ready for the UI, with the message to show if the file could not be used.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct LoadedBindings {
    /// The bindings in force.
    pub bindings: KeyBindings,
    /// Why the defaults are used instead of the file, if they are.
    pub warning: Option<String>,
}

impl From<KeyBindings> for LoadedBindings {
    fn from(bindings: KeyBindings) -> Self {
        LoadedBindings {
            bindings,
            warning: None,
        }
    }
}

/// Where `station.toml` lives for this user (XDG on Linux), or `None` without a home directory.
pub fn default_config_path() -> Option<PathBuf> {
    directories::ProjectDirs::from("", "", "nao-station")
        .map(|directories| directories.config_dir().join(CONFIG_FILE_NAME))
}

/// Parse the UI's part of a config file's text. `path` only names the file in errors.
pub fn parse_bindings(text: &str, path: &Path) -> Result<KeyBindings, ConfigError> {
    let file: StationConfigFile = toml::from_str(text).map_err(|error| ConfigError::Parse {
        path: path.to_path_buf(),
        message: error.message().to_string() + &location(text, error.span()),
    })?;
    if file.version != CONFIG_VERSION {
        return Err(ConfigError::Version {
            path: path.to_path_buf(),
            found: file.version,
        });
    }
    let mut bindings = KeyBindings::default();
    for (field, value) in &file.keys {
        let known = || {
            KeyBindings::default()
                .fields()
                .iter()
                .map(|(name, _)| *name)
                .collect::<Vec<_>>()
                .join(", ")
        };
        let key = KeyPress::parse(value).map_err(|reason| ConfigError::BadKey {
            path: path.to_path_buf(),
            field: field.clone(),
            reason,
        })?;
        let slot = bindings
            .field_mut(field)
            .ok_or_else(|| ConfigError::UnknownAction {
                path: path.to_path_buf(),
                field: field.clone(),
                known: known(),
            })?;
        *slot = key;
    }
    bindings.validate().map_err(|source| ConfigError::Conflict {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(bindings)
}

fn location(text: &str, span: Option<std::ops::Range<usize>>) -> String {
    let Some(span) = span else {
        return String::new();
    };
    let before = text.get(..span.start).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    format!(" (line {line})")
}

/// Read the bindings from `path`. A missing file is not an error: it means the defaults.
pub fn load_bindings(path: &Path) -> Result<KeyBindings, ConfigError> {
    match std::fs::read_to_string(path) {
        Ok(text) => parse_bindings(&text, path),
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => Ok(KeyBindings::default()),
        Err(source) => Err(ConfigError::Read {
            path: path.to_path_buf(),
            source,
        }),
    }
}

/// The bindings from `path` (or the user's default path), falling back to the defaults with a warning
/// that names the problem. Never fails.
pub fn load_bindings_or_default(path: Option<&Path>) -> LoadedBindings {
    let default_path = default_config_path();
    let Some(path) = path.or(default_path.as_deref()) else {
        return LoadedBindings::default();
    };
    match load_bindings(path) {
        Ok(bindings) => bindings.into(),
        Err(error) => LoadedBindings {
            bindings: KeyBindings::default(),
            warning: Some(format!("{error}; using the default keys")),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<KeyBindings, ConfigError> {
        parse_bindings(text, Path::new("/home/op/.config/nao-station/station.toml"))
    }

    #[test]
    fn overrides_only_the_keys_given() {
        let keys = parse("version = 1\n[keys]\nwalk = \"W\"\nemergency_stop = \"f1\"\n").unwrap();
        assert_eq!(keys.walk, KeyPress::char('W'));
        assert_eq!(
            keys.emergency_stop,
            KeyPress::plain(super::super::keys::Key::Function(1))
        );
        assert_eq!(keys.arm, KeyPress::char('a'));
        assert_eq!(parse("version = 1\n").unwrap(), KeyBindings::default());
    }

    #[test]
    fn errors_name_file_field_and_value() {
        let message = parse("version = 1\n[keys]\nwalk = \"banana\"\n")
            .unwrap_err()
            .to_string();
        assert!(
            message.contains("station.toml") && message.contains("keys.walk"),
            "{message}"
        );
        assert!(message.contains("banana"), "{message}");

        let message = parse("version = 1\n[keys]\nfly = \"f\"\n")
            .unwrap_err()
            .to_string();
        assert!(message.contains("keys.fly is not an action"), "{message}");

        let message = parse("version = 1\ncolour = \"red\"\n").unwrap_err().to_string();
        assert!(
            message.contains("colour") && message.contains("line 2"),
            "{message}"
        );

        let message = parse("version = 2\n").unwrap_err().to_string();
        assert!(message.contains("version = 2"), "{message}");

        let message = parse("version = 1\n[keys]\nwalk = \"a\"\n")
            .unwrap_err()
            .to_string();
        assert!(message.contains("keys.arm and keys.walk"), "{message}");

        assert!(parse("[keys]\n").unwrap_err().to_string().contains("version"));
    }

    #[test]
    fn bad_file_falls_back_to_defaults_with_a_warning() {
        let directory = std::env::temp_dir().join(format!("ui-config-test-{}", std::process::id()));
        std::fs::create_dir_all(&directory).unwrap();
        let path = directory.join("station.toml");
        std::fs::write(&path, "version = 1\n[keys]\narm = \"\"\n").unwrap();
        let loaded = load_bindings_or_default(Some(&path));
        assert_eq!(loaded.bindings, KeyBindings::default());
        let warning = loaded.warning.unwrap();
        assert!(
            warning.contains("keys.arm") && warning.contains("default keys"),
            "{warning}"
        );

        let missing = load_bindings_or_default(Some(&directory.join("absent.toml")));
        assert_eq!(missing, LoadedBindings::default());
        std::fs::remove_dir_all(&directory).unwrap();
    }
}
