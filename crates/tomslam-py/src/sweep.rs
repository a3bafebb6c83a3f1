//! Sweeps from Python: list a spec's runs, run one run (in any process: the arguments are
//! plain text, dicts and lists, so they pickle), merge records into the folder `tomslam sweep`
//! writes. The engine that spreads the runs out (Dask, a job array) is the caller's; see
//! `python/tomslam/_sweep.py`.

use crate::columns::to_python;
use crate::errors::{Failure, Kind};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};
use tomslam::sweep::{RunKey, RunRecord, SweepError, SweepManifest, SweepSpec, merge, run_one};

impl From<SweepError> for Failure {
    fn from(e: SweepError) -> Self {
        let kind = match &e {
            SweepError::Run { .. } => Kind::Mission,
            SweepError::Scenario { .. } => Kind::Scenario,
            SweepError::Controller { .. } => Kind::Controller,
            _ => Kind::Other,
        };
        let failure = Failure::new(kind, e.to_string());
        match e {
            SweepError::Invalid { field, .. } => failure.with_field(field),
            _ => failure,
        }
    }
}

/// A sweep spec as self-contained text and the folder its relative files are found in.
struct Source {
    text: String,
    base_dir: PathBuf,
}

/// Quotes `s` as a TOML basic string.
fn toml_string(s: &str) -> String {
    toml::Value::String(s.to_owned()).to_string()
}

/// Resolves a spec argument: TOML text (any string with a line break: a spec has several
/// keys) or the path of a spec file. A file is read as `tomslam sweep FILE` reads it: its
/// folder is the base folder and, without a `name`, the sweep is named after the file's stem
/// (written into the text, so that the text alone gives the same sweep).
fn source(spec: &Bound<'_, PyAny>, base_dir: Option<PathBuf>) -> PyResult<Source> {
    let text: Option<String> = match spec.extract::<String>() {
        Ok(s) if s.contains('\n') => Some(s),
        _ => None,
    };
    let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
    if let Some(text) = text {
        let base = base_dir.unwrap_or_else(|| PathBuf::from("."));
        return Ok(Source {
            text,
            base_dir: absolute(&base),
        });
    }
    let path: PathBuf = spec.extract().map_err(|_| {
        Failure::other("spec: give the TOML text of a sweep spec or the path of a spec file")
    })?;
    let text = tomslam::input::read_text_bounded(&path, tomslam::input::MAX_DOCUMENT_BYTES)
        .map_err(|e| {
            Failure::from(SweepError::Io {
                path: path.display().to_string(),
                message: e.to_string(),
            })
        })?;
    let named = toml::from_str::<toml::Table>(&text).is_ok_and(|t| t.contains_key("name"));
    let text = match path.file_stem() {
        Some(stem) if !named => {
            format!("name = {}\n{text}", toml_string(&stem.to_string_lossy()))
        }
        _ => text,
    };
    let parent = path.parent().unwrap_or(Path::new(""));
    Ok(Source {
        text,
        base_dir: absolute(&base_dir.unwrap_or_else(|| parent.to_path_buf())),
    })
}

impl Source {
    fn parse(&self) -> Result<SweepSpec, Failure> {
        Ok(SweepSpec::from_toml_str(&self.text, &self.base_dir)?)
    }
}

/// Deserialises `obj` into `T`, naming the entry that does not fit.
fn from_object<T: DeserializeOwned>(obj: &Bound<'_, PyAny>, what: &str) -> Result<T, Failure> {
    let mut de = pythonize::Depythonizer::from_object(obj);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        if path == "." || path.is_empty() {
            Failure::other(format!("invalid {what}: {inner}"))
        } else {
            Failure::other(format!("invalid {what}: `{path}`: {inner}")).with_field(path)
        }
    })
}

/// The spec as self-contained TOML text and the absolute folder its relative scenario and law
/// files are found in: `(text, base_dir)`. Pass these to `sweep_run_one` in a worker.
///
/// `spec`: TOML text (a string with a line break) or the path of a spec file (then `base_dir`
/// defaults to the file's folder and a missing `name` is set to the file's stem, as
/// `tomslam sweep FILE` does); `base_dir` defaults to the current folder for text.
#[pyfunction]
#[pyo3(signature = (spec, base_dir=None))]
fn sweep_source(spec: &Bound<'_, PyAny>, base_dir: Option<PathBuf>) -> PyResult<(String, PathBuf)> {
    let s = source(spec, base_dir)?;
    s.parse()?;
    Ok((s.text, s.base_dir))
}

/// The sweep's manifest, as in `runs.json`: name, fingerprint, scenarios, grid, controllers,
/// seeds. `spec` and `base_dir` as for `sweep_source`. Raises `TomslamError` (or
/// `ScenarioError`, `ControllerError`) naming the field for a bad spec.
#[pyfunction]
#[pyo3(signature = (spec, base_dir=None))]
fn sweep_manifest<'py>(
    py: Python<'py>,
    spec: &Bound<'py, PyAny>,
    base_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let spec = source(spec, base_dir)?.parse()?;
    to_python(py, spec.manifest())
}

/// Every run of the sweep, in the fixed order (scenario, grid assignment, controller, seed),
/// each as its key: `{"scenario", "params": [{"field", "value"}], "controller", "seed"}`.
/// `spec` and `base_dir` as for `sweep_source`.
#[pyfunction]
#[pyo3(signature = (spec, base_dir=None))]
fn sweep_runs<'py>(
    py: Python<'py>,
    spec: &Bound<'py, PyAny>,
    base_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let spec = source(spec, base_dir)?.parse()?;
    to_python(py, &spec.runs())
}

/// Runs one run of the sweep (the key's controller in the key's variant, the key's seed as the
/// noise seed) and returns its record, as in `runs.json`. The same key gives the same record
/// in any process. Runs with the interpreter released. `spec` and `base_dir` as for
/// `sweep_source`; `key` one of `sweep_runs`'s dicts. Raises `TomslamError` for a key that is
/// not a run of the sweep and `MissionError` if the run fails.
#[pyfunction]
#[pyo3(signature = (spec, key, base_dir=None))]
fn sweep_run_one<'py>(
    py: Python<'py>,
    spec: &Bound<'py, PyAny>,
    key: &Bound<'py, PyAny>,
    base_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let source = source(spec, base_dir)?;
    let key: RunKey = from_object(key, "run key")?;
    let record = crate::detached(py, || Ok(run_one(&source.parse()?, &key)?))?;
    to_python(py, &record)
}

/// Merges run records (in any order; every run exactly once, all of this sweep) into the
/// sweep's result and, with `out`, writes the folder `tomslam sweep` writes (`runs.csv`,
/// `runs.json`, `summary.csv`, `summary.md`, `sweep.png`, `sweep.svg`: the same bytes). The
/// folder must be new, empty or an earlier tomslam output holding only the files it wrote.
///
/// `manifest_or_spec`: a manifest dict (`sweep_manifest`) or a spec as for `sweep_source`.
/// Returns `{"manifest", "records" (in run order), "summary" (one row per variant ×
/// controller), "summary_md" (the text of summary.md), "files" (the paths written, or
/// None)}`. Raises `TomslamError` naming the missing, duplicated or foreign runs.
#[pyfunction]
#[pyo3(signature = (manifest_or_spec, records, out=None, *, base_dir=None))]
fn sweep_merge<'py>(
    py: Python<'py>,
    manifest_or_spec: &Bound<'py, PyAny>,
    records: &Bound<'py, PyAny>,
    out: Option<PathBuf>,
    base_dir: Option<PathBuf>,
) -> PyResult<Bound<'py, PyAny>> {
    let manifest: SweepManifest = if manifest_or_spec.is_instance_of::<PyDict>() {
        from_object(manifest_or_spec, "sweep manifest")?
    } else {
        source(manifest_or_spec, base_dir)?
            .parse()?
            .manifest()
            .clone()
    };
    let records: Vec<RunRecord> = from_object(records, "run records")?;
    let (merged, files) = crate::detached(py, || {
        let merged = merge(&manifest, records)?;
        let files = match &out {
            Some(out) => Some(crate::outdir::write_folder(out, |dir| {
                Ok(merged.write(dir)?)
            })?),
            None => None,
        };
        Ok((merged, files))
    })?;
    let result = to_python(py, &merged)?.cast_into::<PyDict>()?;
    result.set_item("summary_md", merged.summary_markdown())?;
    result.set_item("files", files)?;
    Ok(result.into_any())
}

/// Adds the functions to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(sweep_source, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_manifest, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_runs, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_run_one, m)?)?;
    m.add_function(wrap_pyfunction!(sweep_merge, m)?)
}
