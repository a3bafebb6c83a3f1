//! Outputs written with the command line's rules (the library's [`tomslam::output`] policy),
//! checked before the work as the command line checks `--out` and `--mcap`: an output folder
//! must be new, empty or an earlier tomslam output holding only the files its manifest lists
//! (which are replaced), and no output may be, or be a folder holding, one of the call's
//! input files. Files go into a staging folder beside the target that is renamed into place
//! at the end, and removed on an error.

use crate::errors::Failure;
use pyo3::prelude::*;
use std::path::{Path, PathBuf};
use tomslam::output::{Inputs, OutDir, OutputError};

/// The failure of an output check: a `TomslamError` with the policy's message, naming the
/// argument (`option` is `out =`, `mcap =`, …; `.field` is the argument's name).
fn failure(option: &str, e: &OutputError) -> Failure {
    let failure = Failure::other(e.to_string());
    match option.trim_end_matches(['=', ' ']) {
        "" => failure,
        name => failure.with_field(name),
    }
}

/// The input file of a scenario argument, if it names one (see
/// [`tomslam::scenario::ScenarioSource`]). A `Scenario` object or an embedded name reads no
/// file.
pub fn scenario_file(obj: Option<&Bound<'_, PyAny>>) -> Option<PathBuf> {
    let obj = obj.filter(|o| !o.is_none())?;
    if obj.cast::<crate::scenario::PyScenario>().is_ok() {
        return None;
    }
    let path: PathBuf = obj.extract().ok()?;
    tomslam::scenario::ScenarioSource::of(&path)
        .input_file()
        .map(Path::to_path_buf)
}

/// The inputs of a call: the given files (those that do not exist are skipped).
pub fn inputs<P: AsRef<Path>>(files: impl IntoIterator<Item = P>) -> Inputs {
    Inputs::new().with(files)
}

/// Checks, before the work, that the folder `target` (the argument `option`, e.g. `out =`)
/// may be written: see [`tomslam::output::check_dir`].
pub fn check_folder(option: &str, target: &Path, inputs: &Inputs) -> Result<(), Failure> {
    tomslam::output::check_dir(option, target, inputs).map_err(|e| failure(option, &e))
}

/// Checks, before the work, that the single file `path` (the argument `option`, e.g.
/// `mcap =`) may be written: see [`tomslam::output::check_file`].
pub fn check_file(option: &str, path: &Path, inputs: &Inputs) -> Result<(), Failure> {
    tomslam::output::check_file(option, path, inputs).map_err(|e| failure(option, &e))
}

/// Writes the folder `target` (the argument `option`) with `write(staging_dir)`, which
/// returns the files it wrote; returns their final paths. The folder is checked again against
/// `inputs` when it is prepared and when it is committed.
pub fn write_folder<F>(
    option: &str,
    target: &Path,
    inputs: &Inputs,
    write: F,
) -> Result<Vec<PathBuf>, Failure>
where
    F: FnOnce(&Path) -> Result<Vec<PathBuf>, Failure>,
{
    let out = OutDir::new(option, target, inputs).map_err(|e| failure(option, &e))?;
    let files = write(out.path())?;
    let files: Vec<PathBuf> = files.iter().map(|f| out.final_path(f)).collect();
    out.commit().map_err(|e| failure(option, &e))?;
    Ok(files)
}
