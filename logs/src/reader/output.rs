//! Where the log tools write: refusals before any work, and a temporary file renamed into place at the end.
//!
//! A log is often the only copy of a session, so no tool may destroy one by accident: an output that
//! already exists is refused unless the caller passes [`Overwrite::Replace`], an output that is one of the
//! inputs is refused always (the same file by canonical path or by device and inode, so `./a.mcap`,
//! `a.mcap`, a symlink and a hard link all count), and the bytes go to a fresh temporary file in the
//! output's own directory (so the rename cannot cross file systems) that is renamed into place only once
//! it is complete and synced. On any error the temporary file is removed.

use std::fs::{File, OpenOptions};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use crate::error::LogsError;

/// What to do when the output already exists.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Overwrite {
    /// Refuse (the default; `--force` on the command line asks for [`Overwrite::Replace`]).
    #[default]
    Refuse,
    /// Replace it (never when it is one of the inputs).
    Replace,
}

/// Refuse `output` if it is one of `inputs`, or if it exists and `overwrite` is [`Overwrite::Refuse`].
pub fn check_output(inputs: &[&Path], output: &Path, overwrite: Overwrite) -> Result<(), LogsError> {
    for input in inputs {
        if same_file(input, output) {
            return Err(LogsError::OutputIsInput {
                output: output.to_path_buf(),
                input: input.to_path_buf(),
            });
        }
    }
    // `symlink_metadata`: a dangling symlink exists too, and writing through it would surprise.
    if overwrite == Overwrite::Refuse && std::fs::symlink_metadata(output).is_ok() {
        return Err(LogsError::OutputExists {
            path: output.to_path_buf(),
        });
    }
    Ok(())
}

/// Whether `left` and `right` name the same existing file.
pub(crate) fn same_file(left: &Path, right: &Path) -> bool {
    let (Ok(left_meta), Ok(right_meta)) = (std::fs::metadata(left), std::fs::metadata(right)) else {
        return false;
    };
    if same_inode(&left_meta, &right_meta) {
        return true;
    }
    matches!(
        (std::fs::canonicalize(left), std::fs::canonicalize(right)),
        (Ok(left), Ok(right)) if left == right
    )
}

#[cfg(unix)]
fn same_inode(left: &std::fs::Metadata, right: &std::fs::Metadata) -> bool {
    use std::os::unix::fs::MetadataExt;
    left.dev() == right.dev() && left.ino() == right.ino()
}

#[cfg(not(unix))]
fn same_inode(_: &std::fs::Metadata, _: &std::fs::Metadata) -> bool {
    false
}

/// A temporary file beside the output, renamed into place by [`Staged::commit`] and removed on drop if
/// it was not.
pub(crate) struct Staged {
    temporary: PathBuf,
    destination: PathBuf,
    overwrite: Overwrite,
    committed: bool,
}

impl Staged {
    /// Create a fresh temporary file in `destination`'s directory (never one that exists already).
    pub(crate) fn create(destination: &Path, overwrite: Overwrite) -> Result<(Staged, File), LogsError> {
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let name = destination
            .file_name()
            .map(|name| name.to_string_lossy().into_owned())
            .unwrap_or_else(|| "log".into());
        loop {
            let attempt = COUNTER.fetch_add(1, Ordering::Relaxed);
            let temporary =
                destination.with_file_name(format!(".{name}.{}-{attempt}.partial", std::process::id()));
            match OpenOptions::new().write(true).create_new(true).open(&temporary) {
                Ok(file) => {
                    let staged = Staged {
                        temporary,
                        destination: destination.to_path_buf(),
                        overwrite,
                        committed: false,
                    };
                    return Ok((staged, file));
                }
                Err(error) if error.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(source) => return Err(LogsError::io("create temporary file", temporary, source)),
            }
        }
    }

    /// Where the bytes go until [`Staged::commit`].
    pub(crate) fn path(&self) -> &Path {
        &self.temporary
    }

    /// Move the finished temporary file to its destination. Without [`Overwrite::Replace`] a file that
    /// appeared there in the meantime is still refused: a hard link fails on an existing name, where a
    /// rename would replace it.
    pub(crate) fn commit(mut self) -> Result<(), LogsError> {
        if self.overwrite == Overwrite::Refuse {
            match std::fs::hard_link(&self.temporary, &self.destination) {
                Ok(()) => {
                    self.committed = true;
                    let _ = std::fs::remove_file(&self.temporary);
                    return Ok(());
                }
                Err(error) if error.kind() == std::io::ErrorKind::AlreadyExists => {
                    return Err(LogsError::OutputExists {
                        path: self.destination.clone(),
                    });
                }
                // A file system without hard links: fall back to the rename after one more look.
                Err(_) if std::fs::symlink_metadata(&self.destination).is_ok() => {
                    return Err(LogsError::OutputExists {
                        path: self.destination.clone(),
                    });
                }
                Err(_) => {}
            }
        }
        std::fs::rename(&self.temporary, &self.destination)
            .map_err(|source| LogsError::io("move finished file into place", &self.destination, source))?;
        self.committed = true;
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        if !self.committed {
            let _ = std::fs::remove_file(&self.temporary);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Directory(PathBuf);

    impl Drop for Directory {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    fn directory(name: &str) -> Directory {
        let path = std::env::temp_dir().join(format!("logs-output-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).unwrap();
        Directory(path)
    }

    #[test]
    fn the_same_file_is_found_by_any_name_and_an_existing_output_needs_replace() {
        let directory = directory("same");
        let input = directory.0.join("a.mcap");
        std::fs::write(&input, b"log").unwrap();
        let dotted = directory.0.join(".").join("a.mcap");
        let linked = directory.0.join("hard.mcap");
        std::fs::hard_link(&input, &linked).unwrap();
        for name in [&input, &dotted, &linked] {
            let refused = check_output(&[&input], name, Overwrite::Replace).unwrap_err();
            assert!(matches!(refused, LogsError::OutputIsInput { .. }), "{refused}");
        }
        let other = directory.0.join("b.mcap");
        assert!(check_output(&[&input], &other, Overwrite::Refuse).is_ok());
        std::fs::write(&other, b"keep").unwrap();
        let refused = check_output(&[&input], &other, Overwrite::Refuse).unwrap_err();
        assert!(refused.to_string().contains("pass --force"), "{refused}");
        assert!(check_output(&[&input], &other, Overwrite::Replace).is_ok());
    }

    #[test]
    fn a_staged_file_is_removed_unless_committed_and_a_late_output_is_not_replaced() {
        let directory = directory("staged");
        let destination = directory.0.join("out.mcap");
        let (staged, _file) = Staged::create(&destination, Overwrite::Refuse).unwrap();
        let temporary = staged.path().to_path_buf();
        assert!(temporary.exists());
        drop(staged);
        assert!(!temporary.exists());

        let (staged, _file) = Staged::create(&destination, Overwrite::Refuse).unwrap();
        std::fs::write(&destination, b"appeared meanwhile").unwrap();
        assert!(matches!(staged.commit(), Err(LogsError::OutputExists { .. })));
        assert_eq!(std::fs::read(&destination).unwrap(), b"appeared meanwhile");
        assert_eq!(std::fs::read_dir(&directory.0).unwrap().count(), 1);
    }
}
