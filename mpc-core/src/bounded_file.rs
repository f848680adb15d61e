//! Reading a user's input file without trusting it: a regular file only, and never more than a
//! stated number of bytes.

use std::fs::File;
use std::io::Read;
use std::path::{Path, PathBuf};

/// Why [`read_bounded_text`] refused a file.
#[derive(Debug, thiserror::Error)]
pub enum BoundedFileError {
    /// The file could not be opened or read, or is not UTF-8.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        source: std::io::Error,
    },
    /// Not a regular file (a directory, a device such as `/dev/zero`, a FIFO or a socket),
    /// refused before it is opened, so that nothing blocks or reads without end.
    #[error("{} is not a regular file ({kind})", path.display())]
    NotRegular {
        /// The file.
        path: PathBuf,
        /// What it is.
        kind: &'static str,
    },
    /// Larger than the cap.
    #[error("{} has more than {limit} bytes, the most a {what} may have (not read)", path.display())]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// What the file is meant to be, e.g. "scenario file".
        what: &'static str,
        /// The cap (bytes).
        limit: u64,
    },
}

/// The text of the regular file `path`, refused when it is not a regular file (after following
/// links) or holds more than `limit` bytes: the size is checked from the metadata before
/// reading, and at most `limit + 1` bytes are ever read (a file that grows while it is read).
/// `what` names the file's role in the error.
///
/// # Errors
/// [`BoundedFileError`] saying which of the three it was.
pub fn read_bounded_text(
    path: &Path,
    limit: u64,
    what: &'static str,
) -> Result<String, BoundedFileError> {
    let io = |source| BoundedFileError::Io {
        path: path.to_path_buf(),
        source,
    };
    let metadata = std::fs::metadata(path).map_err(io)?;
    let file_type = metadata.file_type();
    if !file_type.is_file() {
        let kind = if file_type.is_dir() {
            "a directory"
        } else {
            "a device, FIFO or socket"
        };
        return Err(BoundedFileError::NotRegular {
            path: path.to_path_buf(),
            kind,
        });
    }
    let too_large = || BoundedFileError::TooLarge {
        path: path.to_path_buf(),
        what,
        limit,
    };
    if metadata.len() > limit {
        return Err(too_large());
    }
    let mut text = String::new();
    File::open(path)
        .map_err(io)?
        .take(limit.saturating_add(1))
        .read_to_string(&mut text)
        .map_err(io)?;
    if text.len() as u64 > limit {
        return Err(too_large());
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn devices_directories_and_large_files_are_refused_and_a_small_file_read() {
        let error = read_bounded_text(Path::new("/dev/zero"), 1 << 20, "scenario file");
        assert!(
            matches!(error, Err(BoundedFileError::NotRegular { .. })),
            "{error:?}"
        );
        let error = read_bounded_text(&std::env::temp_dir(), 1 << 20, "scenario file");
        assert!(
            matches!(error, Err(BoundedFileError::NotRegular { .. })),
            "{error:?}"
        );
        let file = std::env::temp_dir().join(format!("mpc-bounded-{}.txt", std::process::id()));
        std::fs::write(&file, "0123456789").unwrap();
        assert_eq!(read_bounded_text(&file, 10, "test").unwrap(), "0123456789");
        let error = read_bounded_text(&file, 9, "test file")
            .unwrap_err()
            .to_string();
        assert!(
            error.contains("more than 9 bytes") && error.contains("test file"),
            "{error}"
        );
        std::fs::remove_file(&file).unwrap();
        let error = read_bounded_text(&file, 9, "test").unwrap_err();
        assert!(matches!(error, BoundedFileError::Io { .. }), "{error:?}");
    }
}
