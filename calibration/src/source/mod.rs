//! Where each shipped calibration comes from: a file named on the command line, else a file of the
//! expected name in the user's calibration directory, else the copy built into the binary.
//!
//! The order lets an installed binary run anywhere on its embedded defaults while a lab keeps its own
//! tuned files in one place (`~/.config/nao-station/calibration/` on Linux) or tries one for a single run.
//! An override that exists but cannot be used is an error naming the file and the problem, never a quiet
//! fall-back to the default: a station that silently ignored a user's model would report results for a
//! model nobody chose. Only the absence of a user-config file means "use the default". [`Resolved`] says
//! which one was used, in a line a person reads at start-up.
//!
//! This module does not look the user's directory up itself (the caller passes it, from `directories`),
//! so it reads no environment and its tests need no home directory.

mod shipped;
#[cfg(test)]
mod tests;

use std::borrow::Cow;
use std::fmt;
use std::io::ErrorKind;
use std::path::{Path, PathBuf};

pub use shipped::{
    ALL, GAIT_DATABASE, HAND_TUNED_POLICY, LEARNED_POLICY, Shipped, TDSM_MODEL, TDSM_MODEL_ORDINARY,
    TDSM_MODELS, WALK_CYCLE, tdsm_model_named,
};

use crate::file::{self, FileError, Versioned};

/// The directory, inside the application's configuration directory, that holds calibration overrides.
pub const USER_SUBDIRECTORY: &str = "calibration";

/// Where a calibration was read from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Source {
    /// A file named on the command line.
    Flag(PathBuf),
    /// A file of the expected name in the user's calibration directory.
    UserConfig(PathBuf),
    /// The copy built into the binary.
    Embedded,
}

impl Source {
    /// The file read, if any.
    pub fn path(&self) -> Option<&Path> {
        match self {
            Source::Flag(path) | Source::UserConfig(path) => Some(path),
            Source::Embedded => None,
        }
    }
}

/// A parsed calibration and where it came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved<T> {
    /// The calibration.
    pub value: T,
    /// Where it was read from.
    pub source: Source,
    /// Which calibration it is.
    pub shipped: Shipped,
}

impl<T> Resolved<T> {
    /// One line for a person: `gait database: embedded default (built into this binary from
    /// calibration/data/gaits.json)` or `terrain model: /home/x/.config/nao-station/calibration/
    /// tdsm_model.json (user config)`.
    pub fn description(&self) -> String {
        let what = self.shipped.what;
        match &self.source {
            Source::Flag(path) => format!("{what}: {} (given on the command line)", path.display()),
            Source::UserConfig(path) => format!("{what}: {} (user config)", path.display()),
            Source::Embedded => format!(
                "{what}: embedded default (built into this binary from {})",
                self.shipped.source_file
            ),
        }
    }

    /// The same origin with another value, e.g. the executable policy a policy file holds.
    pub fn map<U>(self, convert: impl FnOnce(T) -> U) -> Resolved<U> {
        Resolved {
            value: convert(self.value),
            source: self.source,
            shipped: self.shipped,
        }
    }
}

/// A calibration override (or, as a build defect, the embedded copy) that cannot be used.
#[derive(Debug, thiserror::Error)]
pub struct SourceError {
    /// Which calibration, as [`Shipped::what`] names it.
    pub what: &'static str,
    /// Which file was tried.
    pub origin: Source,
    /// What is wrong with it; names the file, and the field where there is one. Boxed so that the
    /// `Ok` path of every resolution does not carry an error-sized result.
    #[source]
    pub error: Box<FileError>,
}

impl fmt::Display for SourceError {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        let what = self.what;
        match &self.origin {
            Source::Flag(_) => write!(
                formatter,
                "the {what} file given on the command line cannot be used: {}",
                self.error
            ),
            Source::UserConfig(_) => write!(
                formatter,
                "the {what} override in the user config directory cannot be used: {} (fix or remove the \
                 file to use the embedded default)",
                self.error
            ),
            Source::Embedded => write!(
                formatter,
                "the {what} built into this binary is broken, a build defect: {}",
                self.error
            ),
        }
    }
}

/// Where the override of `shipped` is looked for in the user's calibration directory `directory`.
pub fn user_file(shipped: &Shipped, directory: &Path) -> PathBuf {
    directory.join(shipped.file_name)
}

/// The embedded copy of `shipped`, parsed as `T`.
pub fn embedded<T: Versioned>(shipped: &Shipped) -> Result<T, FileError> {
    file::parse(Path::new(shipped.source_file), shipped.bytes)
}

/// Resolve a versioned calibration: `flag` if given, else the user-config file in `user_directory` if it
/// exists, else the embedded default.
pub fn resolve<T: Versioned>(
    shipped: &Shipped,
    flag: Option<&Path>,
    user_directory: Option<&Path>,
) -> Result<Resolved<T>, SourceError> {
    resolve_with(shipped, flag, user_directory, file::parse::<T>)
}

/// [`resolve`] with a parser of one's own, for files that hold one of several kinds (policies).
/// `parse` receives the path to name in errors and the bytes.
pub fn resolve_with<T>(
    shipped: &Shipped,
    flag: Option<&Path>,
    user_directory: Option<&Path>,
    parse: impl Fn(&Path, &[u8]) -> Result<T, FileError>,
) -> Result<Resolved<T>, SourceError> {
    let (source, bytes) = match choose(shipped, flag, user_directory) {
        Ok(chosen) => chosen,
        Err((origin, error)) => {
            return Err(SourceError {
                what: shipped.what,
                origin,
                error: Box::new(error),
            });
        }
    };
    let name = source.path().unwrap_or(Path::new(shipped.source_file));
    match parse(name, &bytes) {
        Ok(value) => Ok(Resolved {
            value,
            source,
            shipped: *shipped,
        }),
        Err(error) => Err(SourceError {
            what: shipped.what,
            origin: source,
            error: Box::new(error),
        }),
    }
}

/// The source chosen and its bytes, or the source that failed and why.
type Choice = Result<(Source, Cow<'static, [u8]>), (Source, FileError)>;

/// The source to use and its bytes, or the source that failed and why.
fn choose(shipped: &Shipped, flag: Option<&Path>, user_directory: Option<&Path>) -> Choice {
    let read_error = |path: &Path, source| FileError::Io {
        path: path.to_owned(),
        operation: "read",
        source,
    };
    if let Some(path) = flag {
        // A file asked for by name must exist: a typo in a flag is not a request for the default.
        return match std::fs::read(path) {
            Ok(bytes) => Ok((Source::Flag(path.to_owned()), Cow::Owned(bytes))),
            Err(error) => Err((Source::Flag(path.to_owned()), read_error(path, error))),
        };
    }
    if let Some(directory) = user_directory {
        let path = user_file(shipped, directory);
        match std::fs::read(&path) {
            Ok(bytes) => return Ok((Source::UserConfig(path), Cow::Owned(bytes))),
            // Absent means "no override". A dangling symbolic link is somebody's override gone missing,
            // so it is reported rather than passed over.
            Err(error)
                if error.kind() == ErrorKind::NotFound && std::fs::symlink_metadata(&path).is_err() => {}
            Err(error) => {
                let failure = read_error(&path, error);
                return Err((Source::UserConfig(path), failure));
            }
        }
    }
    Ok((Source::Embedded, Cow::Borrowed(shipped.bytes)))
}
