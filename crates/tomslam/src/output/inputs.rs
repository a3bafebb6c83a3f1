//! The input paths of a command, against which its outputs are checked.

use super::paths::{canonical, file_id};
use std::path::{Path, PathBuf};

/// The input paths of a command, canonicalised once, against which its outputs are checked.
/// Paths that do not exist (an embedded scenario's name, a default) are skipped.
#[derive(Clone, Debug, Default)]
pub struct Inputs {
    paths: Vec<(PathBuf, PathBuf, &'static str)>,
}

impl Inputs {
    /// No inputs.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds an input path (a file or a folder); one that does not exist is skipped.
    pub fn add(&mut self, path: impl AsRef<Path>) -> &mut Self {
        let path = path.as_ref();
        if let Ok(c) = std::fs::canonicalize(path) {
            self.paths.push((path.to_path_buf(), c, "input"));
        }
        self
    }

    /// Adds a path the command writes besides the one checked (another of its outputs), so
    /// that an output folder may not be or contain it; it need not exist yet.
    pub fn add_other_output(&mut self, path: impl AsRef<Path>) -> &mut Self {
        let path = path.as_ref();
        self.paths
            .push((path.to_path_buf(), canonical(path), "other output"));
        self
    }

    /// Adds every path of `paths`.
    pub fn with<P: AsRef<Path>>(mut self, paths: impl IntoIterator<Item = P>) -> Self {
        for p in paths {
            self.add(p);
        }
        self
    }

    /// The input (as given) that `output` is, if any.
    pub(super) fn same_as(&self, output: &Path) -> Option<(&Path, &'static str)> {
        let out = canonical(output);
        let out_id = file_id(output);
        self.paths
            .iter()
            .find(|(_, c, _)| *c == out || (out_id.is_some() && file_id(c) == out_id))
            .map(|(p, _, w)| (p.as_path(), *w))
    }

    /// The input (as given) that the folder `output` is or contains, if any.
    pub(super) fn inside(&self, output: &Path) -> Option<(&Path, bool, &'static str)> {
        let out = canonical(output);
        self.paths
            .iter()
            .find(|(_, c, _)| c.starts_with(&out))
            .map(|(p, c, w)| (p.as_path(), *c == out, *w))
    }
}
