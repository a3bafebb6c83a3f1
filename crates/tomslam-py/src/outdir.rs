//! Output folders written whole or not at all, with the command line's rules: the target must
//! be new, empty or an earlier tomslam output (marked by `.tomslam-output`), which is replaced;
//! files go into a staging folder beside it that is renamed into place at the end, and
//! removed on an error.

use crate::errors::Failure;
use std::path::{Path, PathBuf};

/// The marker file of a folder written by tomslam (the command line's name).
const MARKER: &str = ".tomslam-output";

fn io(what: &str, path: &Path, e: &std::io::Error) -> Failure {
    Failure::other(format!("{what} {}: {e}", path.display()))
}

/// Checks that `target` may be (re)written; returns its parent folder.
fn check_target(target: &Path) -> Result<PathBuf, Failure> {
    if target.file_name().is_none() {
        return Err(Failure::other(format!(
            "out = {}: give a folder name",
            target.display()
        )));
    }
    let parent = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    std::fs::create_dir_all(&parent).map_err(|e| io("cannot create", &parent, &e))?;
    if target.exists() {
        let ours = target.join(MARKER).exists();
        let empty = std::fs::read_dir(target)
            .map_err(|e| io("not a readable folder:", target, &e))?
            .next()
            .is_none();
        if !ours && !empty {
            return Err(Failure::other(format!(
                "out = {}: the folder exists and holds files tomslam did not write; give a new or empty folder",
                target.display()
            )));
        }
    }
    Ok(parent)
}

/// Moves the finished `staging` folder to `target`, replacing an earlier output.
fn commit(staging: &Path, target: &Path) -> Result<(), Failure> {
    std::fs::write(staging.join(MARKER), b"written by tomslam\n")
        .map_err(|e| io("cannot write", staging, &e))?;
    let old = staging.with_extension("old");
    if target.exists() {
        std::fs::rename(target, &old).map_err(|e| io("cannot replace", target, &e))?;
    }
    std::fs::rename(staging, target).map_err(|e| io("cannot create", target, &e))?;
    let _ = std::fs::remove_dir_all(&old);
    Ok(())
}

/// Writes the folder `target` with `write(staging_dir)`, which returns the files it wrote;
/// returns their final paths.
pub fn write_folder<F>(target: &Path, write: F) -> Result<Vec<PathBuf>, Failure>
where
    F: FnOnce(&Path) -> Result<Vec<PathBuf>, Failure>,
{
    let parent = check_target(target)?;
    let name = target
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let staging = parent.join(format!(".{name}.partial-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&staging);
    std::fs::create_dir(&staging).map_err(|e| io("cannot create", &staging, &e))?;
    let result = write(&staging).and_then(|files| {
        commit(&staging, target)?;
        Ok(files)
    });
    match result {
        Ok(files) => Ok(files
            .iter()
            .map(|f| {
                f.strip_prefix(&staging)
                    .map_or_else(|_| f.clone(), |r| target.join(r))
            })
            .collect()),
        Err(e) => {
            let _ = std::fs::remove_dir_all(&staging);
            Err(e)
        }
    }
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
