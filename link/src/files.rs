//! Private files: the link's keys, certificates and trust lists, and the directories that hold them.
//!
//! Whoever can write a trust list can add a station to the robot, and whoever can read a key can be the
//! station, so these files are private whatever the umask: directories are made 0700 and files 0600 with
//! an explicit `chmod`, and a file is written to a fresh temporary file beside it (`O_EXCL`, `O_NOFOLLOW`),
//! synced and renamed into place, so a reader sees the old file or the new one and a planted symbolic link
//! is never written through. Reading is as careful: the file is opened with `O_NOFOLLOW | O_NONBLOCK`, and
//! the opened descriptor must be a regular file no larger than [`SIZE_LIMIT`] that other users can neither
//! read nor write, otherwise it is refused with the path named and, like ssh, the command that fixes it.
//! A key pointing at `/dev/zero` or at a FIFO is thus refused at once instead of exhausting memory or
//! hanging.

use std::fmt;
use std::fs::{File, OpenOptions};
use std::io::{Read, Write};
use std::os::unix::fs::{DirBuilderExt, MetadataExt, OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::LinkError;

/// No key, certificate or trust list is anywhere near this big; anything larger is refused unread.
pub const SIZE_LIMIT: u64 = 64 * 1024;

/// The mode of every file the link writes.
const FILE_MODE: u32 = 0o600;
/// The mode of every directory the link creates.
const DIRECTORY_MODE: u32 = 0o700;

/// Who else may see a file the link reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Privacy {
    /// Keys and trust lists: neither readable nor writable by group or others.
    Secret,
    /// Certificates: public, but not writable by group or others.
    Public,
}

impl Privacy {
    /// The permission bits that must be clear.
    fn forbidden(self) -> u32 {
        match self {
            Privacy::Secret => 0o077,
            Privacy::Public => 0o022,
        }
    }
}

/// Why a file or directory was refused.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FileProblem {
    /// The path is a symbolic link, which is never followed.
    SymbolicLink,
    /// The path is not a regular file (a FIFO, a device, a socket, a directory).
    NotRegular {
        /// What it is instead.
        kind: &'static str,
    },
    /// The file is larger than [`SIZE_LIMIT`].
    TooLarge {
        /// Its size, or the bytes read before giving up.
        bytes: u64,
    },
    /// Group or other users may read or write it.
    OpenToOthers {
        /// Its permission bits.
        mode: u32,
        /// "readable", "writable" or "readable and writable".
        access: &'static str,
        /// The mode that fixes it.
        fix: u32,
    },
    /// A directory that is expected to hold these files is something else.
    NotADirectory,
}

impl FileProblem {
    /// The whole sentence for `path`, as a person reads it.
    pub fn describe(&self, path: &Path) -> String {
        let shown = path.display();
        match self {
            FileProblem::SymbolicLink => format!(
                "{shown} is a symbolic link; keys and trust lists are never read through a link: \
                 replace it with the file itself"
            ),
            FileProblem::NotRegular { kind } => {
                format!("{shown} is {kind}, not a regular file; refusing to read it")
            }
            FileProblem::TooLarge { bytes } => format!(
                "{shown} is larger than {} KiB ({bytes} bytes), too large for a key, certificate or \
                 trust list; refusing to read it",
                SIZE_LIMIT / 1024
            ),
            FileProblem::OpenToOthers { mode, access, fix } => {
                format!("{shown} is {access} by other users (mode {mode:04o}); run: chmod {fix:o} {shown}")
            }
            FileProblem::NotADirectory => format!("{shown} is not a directory"),
        }
    }
}

impl fmt::Display for FileProblem {
    fn fmt(&self, formatter: &mut fmt::Formatter<'_>) -> fmt::Result {
        // Without a path; `LinkError::UnsafeFile` says the whole sentence.
        formatter.write_str(&self.describe(Path::new("the file")))
    }
}

fn refused(path: &Path, problem: FileProblem) -> LinkError {
    LinkError::UnsafeFile {
        path: path.to_owned(),
        problem,
    }
}

fn io_error<'a>(operation: &'static str, path: &'a Path) -> impl FnOnce(std::io::Error) -> LinkError + 'a {
    move |source| LinkError::File {
        operation,
        path: path.to_owned(),
        source,
    }
}

/// What the permission bits `mode` let others do, if anything `forbidden` allows.
fn open_to_others(mode: u32, forbidden: u32) -> Option<&'static str> {
    let exposed = mode & forbidden;
    if exposed == 0 {
        return None;
    }
    let readable = exposed & 0o044 != 0;
    let writable = exposed & 0o022 != 0;
    Some(match (readable, writable) {
        (true, true) => "readable and writable",
        (true, false) => "readable",
        _ => "writable",
    })
}

/// Make sure `directory` exists and only its owner can write to it. Missing directories (and missing
/// parents) are created 0700 whatever the umask; an existing one that group or others can write is
/// refused, because they could replace the files in it.
pub(crate) fn private_directory(directory: &Path) -> Result<(), LinkError> {
    match std::fs::metadata(directory) {
        Ok(metadata) => {
            if !metadata.is_dir() {
                return Err(refused(directory, FileProblem::NotADirectory));
            }
            let mode = metadata.mode() & 0o7777;
            if let Some(access) = open_to_others(mode & 0o022, 0o022) {
                return Err(refused(
                    directory,
                    FileProblem::OpenToOthers {
                        mode,
                        access,
                        fix: DIRECTORY_MODE,
                    },
                ));
            }
            Ok(())
        }
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => create_directories(directory),
        Err(source) => Err(LinkError::File {
            operation: "inspecting",
            path: directory.to_owned(),
            source,
        }),
    }
}

/// Create `directory` and its missing parents 0700 whatever the umask (the parents are typically
/// `~/.config`): the umask may have narrowed the mode further than 0700, or on an odd system not at all.
fn create_directories(directory: &Path) -> Result<(), LinkError> {
    let mut missing = Vec::new();
    let mut current = Some(directory);
    while let Some(path) = current {
        if path.as_os_str().is_empty() || path.exists() {
            break;
        }
        missing.push(path);
        current = path.parent();
    }
    for path in missing.into_iter().rev() {
        match std::fs::DirBuilder::new().mode(DIRECTORY_MODE).create(path) {
            Ok(()) => {
                std::fs::set_permissions(path, std::fs::Permissions::from_mode(DIRECTORY_MODE))
                    .map_err(io_error("setting the permissions of", path))?;
            }
            // Another process made it meanwhile: that one is not ours to chmod.
            Err(error) if error.kind() == std::io::ErrorKind::AlreadyExists => {}
            Err(source) => {
                return Err(LinkError::File {
                    operation: "creating directory",
                    path: path.to_owned(),
                    source,
                });
            }
        }
    }
    Ok(())
}

/// What a file's type is, for the refusal message.
fn kind_of(file_type: std::fs::FileType) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    if file_type.is_dir() {
        "a directory"
    } else if file_type.is_fifo() {
        "a FIFO"
    } else if file_type.is_char_device() {
        "a character device"
    } else if file_type.is_block_device() {
        "a block device"
    } else if file_type.is_socket() {
        "a socket"
    } else {
        "not a regular file"
    }
}

/// Read the key, certificate or trust list at `path`: `None` if there is no such file, the bytes if it is
/// a small regular file private enough for `privacy`, and a refusal naming the path otherwise. Never
/// follows a symbolic link and never blocks (a FIFO is refused, not waited on).
pub(crate) fn read_checked(path: &Path, privacy: Privacy) -> Result<Option<Vec<u8>>, LinkError> {
    let opened = OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NOFOLLOW | libc::O_NONBLOCK | libc::O_NOCTTY)
        .open(path);
    let file = match opened {
        Ok(file) => file,
        Err(error) if error.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        // O_NOFOLLOW on a symbolic link fails with ELOOP.
        Err(error) if error.raw_os_error() == Some(libc::ELOOP) => {
            return Err(refused(path, FileProblem::SymbolicLink));
        }
        Err(source) => {
            return Err(LinkError::File {
                operation: "opening",
                path: path.to_owned(),
                source,
            });
        }
    };
    // The descriptor's own metadata: what was opened, not what the path names a moment later.
    let metadata = file.metadata().map_err(io_error("inspecting", path))?;
    if !metadata.file_type().is_file() {
        return Err(refused(
            path,
            FileProblem::NotRegular {
                kind: kind_of(metadata.file_type()),
            },
        ));
    }
    let mode = metadata.mode() & 0o7777;
    if let Some(access) = open_to_others(mode, privacy.forbidden()) {
        return Err(refused(
            path,
            FileProblem::OpenToOthers {
                mode,
                access,
                fix: FILE_MODE,
            },
        ));
    }
    if metadata.len() > SIZE_LIMIT {
        return Err(refused(
            path,
            FileProblem::TooLarge {
                bytes: metadata.len(),
            },
        ));
    }
    // At most one byte past the limit, in case the file grows while it is read.
    let mut contents = Vec::new();
    file.take(SIZE_LIMIT + 1)
        .read_to_end(&mut contents)
        .map_err(io_error("reading", path))?;
    if contents.len() as u64 > SIZE_LIMIT {
        return Err(refused(
            path,
            FileProblem::TooLarge {
                bytes: contents.len() as u64,
            },
        ));
    }
    Ok(Some(contents))
}

/// Distinguishes the temporary files of concurrent writers within one process.
static TEMPORARY: AtomicU64 = AtomicU64::new(0);

/// Replace `path` with `contents`, mode 0600, atomically: a new temporary file beside it (never an
/// existing one, never through a link), synced, renamed over `path`, and the directory synced.
pub(crate) fn write_private(path: &Path, contents: &[u8]) -> Result<(), LinkError> {
    let directory = match path.parent() {
        Some(parent) if !parent.as_os_str().is_empty() => parent.to_owned(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .unwrap_or_default();
    let temporary = directory.join(format!(
        ".{name}.{}.{}.tmp",
        std::process::id(),
        TEMPORARY.fetch_add(1, Ordering::Relaxed)
    ));
    let result = write_new(&temporary, contents)
        .and_then(|()| std::fs::rename(&temporary, path).map_err(io_error("renaming into place", path)));
    if result.is_err() {
        let _ = std::fs::remove_file(&temporary);
        return result;
    }
    // The rename is durable only once the directory is synced.
    File::open(&directory)
        .and_then(|handle| handle.sync_all())
        .map_err(io_error("syncing directory", &directory))
}

fn write_new(temporary: &Path, contents: &[u8]) -> Result<(), LinkError> {
    let mut file = OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(FILE_MODE)
        .custom_flags(libc::O_NOFOLLOW)
        .open(temporary)
        .map_err(io_error("creating", temporary))?;
    // The umask can only narrow the mode given at creation; set it outright so it is exactly 0600.
    file.set_permissions(std::fs::Permissions::from_mode(FILE_MODE))
        .map_err(io_error("setting the permissions of", temporary))?;
    file.write_all(contents).map_err(io_error("writing", temporary))?;
    file.sync_all().map_err(io_error("syncing", temporary))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn others_access_is_named_and_the_fix_is_given() {
        assert_eq!(open_to_others(0o600, 0o077), None);
        assert_eq!(open_to_others(0o644, 0o077), Some("readable"));
        assert_eq!(open_to_others(0o620, 0o077), Some("writable"));
        assert_eq!(open_to_others(0o666, 0o077), Some("readable and writable"));
        assert_eq!(open_to_others(0o644, 0o022), None);
        let problem = FileProblem::OpenToOthers {
            mode: 0o644,
            access: "readable",
            fix: 0o600,
        };
        assert_eq!(
            problem.describe(Path::new("/x/agent-key.der")),
            "/x/agent-key.der is readable by other users (mode 0644); run: chmod 600 /x/agent-key.der"
        );
    }
}
