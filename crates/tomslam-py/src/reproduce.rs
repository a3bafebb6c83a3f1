//! `tomslam.reproduce`: the paper end to end with its report, as `tomslam reproduce` runs it.

use crate::columns::to_python;
use crate::errors::Failure;
use crate::scenario::scenario_arg_or;
use pyo3::prelude::*;
use std::path::PathBuf;
use tomslam::pipeline::reproduce as run_reproduce;
use tomslam::request::ReproduceRequest;
use tomslam::scenario::Scenario;

/// Runs the whole paper on a scenario — collect SLAM data, fit the models, solve the DP, run
/// the control law against the paper's heuristic and the baselines over `runs` seeds — and
/// writes the folder `tomslam reproduce --out DIR` writes (`report.html`, `report.md`,
/// `results.json`, `model.json`, `data.csv`, the figures). Returns `results.json` as a dict.
/// `scenario`: as elsewhere; `None` is the embedded `paper` scenario, as for the CLI.
///
/// `quick`: the small version the tests use (3 seeds, a coarser grid, a smaller sweep).
/// `runs`: seeds per controller (default 20, or 3 with `quick`). The folder must be new,
/// empty or an earlier tomslam output holding only the files it wrote, which are replaced.
#[pyfunction]
#[pyo3(signature = (scenario=None, *, out=PathBuf::from("reproduce-out"), seed=1, quick=false, runs=None),
    text_signature = "(scenario=None, *, out='reproduce-out', seed=1, quick=False, runs=None)")]
fn reproduce(
    py: Python<'_>,
    scenario: Option<&Bound<'_, PyAny>>,
    out: PathBuf,
    seed: u64,
    quick: bool,
    runs: Option<usize>,
) -> PyResult<Py<PyAny>> {
    let inputs = crate::outdir::inputs(crate::outdir::scenario_file(scenario));
    let scenario = scenario_arg_or(scenario, Scenario::paper)?;
    let config = ReproduceRequest {
        runs,
        ..ReproduceRequest::new(quick, seed)
    }
    .config(&scenario)
    .map_err(Failure::from)?;
    crate::outdir::check_folder("out =", &out, &inputs)?;
    let results = crate::detached(py, || {
        let (results, artefacts) = run_reproduce(&scenario, &config, &tomslam::progress::Silent)?;
        crate::outdir::write_folder("out =", &out, &inputs, |dir| {
            Ok(tomslam::report::reproduction::write_report(
                &scenario, &results, &artefacts, dir,
            )?)
        })?;
        Ok(results)
    })?;
    Ok(to_python(py, &results)?.unbind())
}

/// Adds the function to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(reproduce, m)?)
}
