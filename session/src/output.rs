//! Files the batch tools (the lab's, and `station run --plot`) write only where the operator asked, and
//! never over an existing file unless told to: [`check_new_output`] runs before the (long) work starts,
//! so a sweep never runs for an hour and then refuses to write, and a plot from yesterday is never lost
//! by accident. It lives here, not in the lab, because the operator's station may not import the lab.

use std::path::Path;

/// An output file that exists already, without `--force`. `station` exits with status 2 for it, as for
/// any refused argument.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{flag} {path}: the file exists; pass --force to overwrite it, or name another file")]
pub struct OutputExists {
    /// The option that named the file.
    pub flag: &'static str,
    /// The file, as given.
    pub path: String,
}

/// Refuse `path` (given with `flag`) if it exists and `force` is not set.
pub fn check_new_output(path: &Path, flag: &'static str, force: bool) -> Result<(), OutputExists> {
    if !force && path.exists() {
        return Err(OutputExists {
            flag,
            path: path.display().to_string(),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_existing_file_is_refused_unless_forced_and_a_new_one_is_not() {
        let path = std::env::temp_dir().join(format!("session-output-{}.png", std::process::id()));
        let _ = std::fs::remove_file(&path);
        assert_eq!(check_new_output(&path, "--plot", false), Ok(()));
        std::fs::write(&path, b"yesterday's plot").unwrap();
        let error = check_new_output(&path, "--plot", false).unwrap_err();
        assert_eq!(
            error.to_string(),
            format!(
                "--plot {}: the file exists; pass --force to overwrite it, or name another file",
                path.display()
            )
        );
        assert_eq!(check_new_output(&path, "--plot", true), Ok(()));
        std::fs::remove_file(&path).unwrap();
    }
}
