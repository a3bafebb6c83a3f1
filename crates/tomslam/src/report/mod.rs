//! Reports: serialisable results and their exporters (CSV, JSON, Markdown, HTML, figures).

pub mod bank;
pub mod consistency;
pub mod mcap;
pub mod mission;
pub mod plan;
pub mod plot;
pub mod reproduction;
pub mod robustness;
pub mod solve;
pub mod table;

use std::path::Path;

/// An error writing a report.
#[derive(Debug, thiserror::Error)]
pub enum ReportError {
    /// A file could not be written.
    #[error("cannot write {path}: {message}")]
    Io {
        /// The file.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// Data could not be formatted.
    #[error("cannot format report data: {0}")]
    Format(String),
    /// A figure failed.
    #[error(transparent)]
    Plot(#[from] plot::PlotError),
}

/// Writes `bytes` to `path` through a staging file in the same folder that is renamed into
/// place, so a reader never sees a half-written file; a target that exists and is not a
/// regular file (a device, a FIFO, a folder, a symbolic link) is refused (see
/// [`crate::output::write_file`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ReportError> {
    crate::output::write_file(path, bytes).map_err(|e| ReportError::Io {
        path: path.display().to_string(),
        message: e.to_string(),
    })
}
