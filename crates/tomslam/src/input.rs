//! Reading input files with a bound on their size: a scenario, model, law or data file is
//! read only if it is a regular file no larger than the limit for its kind, so that a device
//! (`/dev/zero`), a pipe or a huge file gives a clear error instead of filling memory.

use std::fs::File;
use std::io::Read;
use std::path::Path;

/// Largest scenario TOML or model JSON file (16 MiB; the embedded scenarios are about 5 KiB).
pub const MAX_DOCUMENT_BYTES: u64 = 16 << 20;
/// Largest data table: a control-law CSV (a law at the grid limit of 2²⁴ nodes is about
/// 700 MiB) or a transitions CSV for `fit` (1 GiB).
pub const MAX_TABLE_BYTES: u64 = 1 << 30;

/// Why an input file cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// The path is a directory, device or pipe.
    #[error("{path} is not a regular file")]
    NotAFile {
        /// The path given.
        path: String,
    },
    /// The file is larger than its kind allows.
    #[error("{path} is {size} bytes, more than the limit of {limit} bytes for this kind of file")]
    TooLarge {
        /// The path given.
        path: String,
        /// Its size (bytes).
        size: u64,
        /// The limit (bytes).
        limit: u64,
    },
    /// The operating system could not open or read it.
    #[error("cannot read {path}: {error}")]
    Io {
        /// The path given.
        path: String,
        /// The operating system's error.
        error: std::io::Error,
    },
}

/// Opens `path` for reading if it is a regular file of at most `limit` bytes. The reader
/// stops at `limit` bytes even if the file grows meanwhile.
///
/// # Errors
/// [`InputError`], naming the path.
pub fn open_bounded(path: &Path, limit: u64) -> Result<std::io::Take<File>, InputError> {
    let shown = || path.display().to_string();
    let io = |error| InputError::Io {
        path: shown(),
        error,
    };
    // `metadata` first: opening a pipe for reading would block until a writer comes.
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(InputError::NotAFile { path: shown() });
    }
    if meta.len() > limit {
        return Err(InputError::TooLarge {
            path: shown(),
            size: meta.len(),
            limit,
        });
    }
    Ok(File::open(path).map_err(io)?.take(limit))
}

/// Reads a UTF-8 text file of at most `limit` bytes (see [`open_bounded`]).
///
/// # Errors
/// [`InputError`], naming the path; text that is not UTF-8 is an [`InputError::Io`].
pub fn read_text_bounded(path: &Path, limit: u64) -> Result<String, InputError> {
    let mut text = String::new();
    open_bounded(path, limit)?
        .read_to_string(&mut text)
        .map_err(|error| InputError::Io {
            path: path.display().to_string(),
            error,
        })?;
    Ok(text)
}
