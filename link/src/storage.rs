//! Atomic file writes for keys and trust lists: write a temporary file beside the target, sync it, rename.

use std::io::Write;
use std::path::Path;

use crate::error::LinkError;

/// Replace `path` with `contents` atomically; `private` files get mode 0600.
pub(crate) fn write_atomically(path: &Path, contents: &[u8], private: bool) -> Result<(), LinkError> {
    let temporary = path.with_extension("tmp");
    let failed = |operation: &'static str| {
        move |source| LinkError::File {
            operation,
            path: path.to_owned(),
            source,
        }
    };
    let mut file = std::fs::File::create(&temporary).map_err(failed("creating"))?;
    if private {
        restrict(&file).map_err(failed("restricting permissions of"))?;
    }
    file.write_all(contents).map_err(failed("writing"))?;
    file.sync_all().map_err(failed("syncing"))?;
    std::fs::rename(&temporary, path).map_err(failed("renaming into place"))?;
    Ok(())
}

#[cfg(unix)]
fn restrict(file: &std::fs::File) -> std::io::Result<()> {
    use std::os::unix::fs::PermissionsExt;
    file.set_permissions(std::fs::Permissions::from_mode(0o600))
}

#[cfg(not(unix))]
fn restrict(_file: &std::fs::File) -> std::io::Result<()> {
    Ok(())
}
