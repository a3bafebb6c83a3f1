//! Why an output cannot be written (`OutputError`), and I/O errors turned into it.

use std::path::Path;

/// Why an output cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// The target exists and is not a regular file (or, for a folder, not a folder).
    #[error(
        "{option} {path}: exists and is {kind}; tomslam writes only to a new path or over a regular file it may replace (give another path)"
    )]
    NotRegular {
        /// The option or argument naming the path, e.g. `--mcap`.
        option: String,
        /// The path given.
        path: String,
        /// What it is, e.g. `a character device`.
        kind: &'static str,
    },
    /// The output folder exists and is not a folder.
    #[error(
        "{option} {path}: exists and is {kind}, not a folder; give a new folder, an empty one or one tomslam wrote"
    )]
    NotAFolder {
        /// The option naming the folder.
        option: String,
        /// The path given.
        path: String,
        /// What it is, e.g. `a symbolic link`.
        kind: &'static str,
    },
    /// The output is one of the command's inputs, or a folder holding one.
    #[error("{option} {path}: {relation} the {what} {input}; give another output path")]
    IsInput {
        /// The option naming the output.
        option: String,
        /// The output path given.
        path: String,
        /// `is` or `contains`.
        relation: &'static str,
        /// `input`, or `other output` for another output of the command.
        what: &'static str,
        /// The input (or other output) path.
        input: String,
    },
    /// The output folder holds files tomslam did not write (or wrote without a manifest).
    #[error(
        "{option} {path}: the folder exists and holds files tomslam did not write ({files}); give a new or empty folder, or one written by tomslam"
    )]
    Foreign {
        /// The option naming the folder.
        option: String,
        /// The folder.
        path: String,
        /// Some of the foreign files.
        files: String,
    },
    /// The path has no file name, or its folder does not exist.
    #[error("{option} {path}: {reason}")]
    BadPath {
        /// The option naming the path.
        option: String,
        /// The path given.
        path: String,
        /// What is wrong and what would be valid.
        reason: String,
    },
    /// The operating system refused.
    #[error("cannot write {path}: {message}")]
    Io {
        /// The file or folder.
        path: String,
        /// The operating system's message.
        message: String,
    },
}

pub(super) fn io_err(path: &Path, e: &std::io::Error) -> OutputError {
    OutputError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    }
}
