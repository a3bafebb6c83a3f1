//! Output folders written whole or not at all, with the command line's rules (the library's
//! [`tomslam::output`] policy): the target must be new, empty or an earlier tomslam output
//! holding only the files its manifest lists, which are replaced; files go into a staging
//! folder beside it that is renamed into place at the end, and removed on an error.

use crate::errors::Failure;
use std::path::{Path, PathBuf};
use tomslam::output::{Inputs, OutDir};

fn failure(e: &tomslam::output::OutputError) -> Failure {
    Failure::other(e.to_string())
}

/// Writes the folder `target` with `write(staging_dir)`, which returns the files it wrote;
/// returns their final paths.
pub fn write_folder<F>(target: &Path, write: F) -> Result<Vec<PathBuf>, Failure>
where
    F: FnOnce(&Path) -> Result<Vec<PathBuf>, Failure>,
{
    let out = OutDir::new("out =", target, &Inputs::new()).map_err(|e| failure(&e))?;
    let files = write(out.path())?;
    let files: Vec<PathBuf> = files.iter().map(|f| out.final_path(f)).collect();
    out.commit().map_err(|e| failure(&e))?;
    Ok(files)
}

/// The text of `name` in a folder `write_folder` wrote, for a function that returns that file
/// as a dict.
pub fn read_back(folder: &Path, name: &str) -> Result<String, Failure> {
    let path = folder.join(name);
    std::fs::read_to_string(&path)
        .map_err(|e| Failure::other(format!("reading {}: {e}", path.display())))
}

/// `json.loads(text)`.
pub fn json_loads(py: pyo3::Python<'_>, text: String) -> pyo3::PyResult<pyo3::Py<pyo3::PyAny>> {
    use pyo3::types::PyAnyMethods;
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}
