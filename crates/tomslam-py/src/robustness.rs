//! `tomslam.robustness`: the paper's whole method at points around a scenario, as
//! `tomslam robustness` runs it.

use crate::columns::to_python;
use crate::errors::Failure;
use crate::scenario::scenario_arg_or;
use pyo3::prelude::*;
use std::path::PathBuf;
use tomslam::pipeline::LOW_FLOOR;
use tomslam::request::RobustnessRequest;
use tomslam::scenario::Scenario;
use tomslam::study::robustness::robustness as run_robustness;

/// Runs the paper's whole method — collect, fit, certified DP, its law and the paper's
/// heuristic over `runs` seeds — at points around `scenario` (default `"paper"`, as for
/// `tomslam robustness`; `"corridor"` or a scenario of your own), one change at a time: odometry
/// noise standard deviations scaled by each of `noise` (default 0.8, 0.9, 1.1, 1.2), beacon
/// spacing (over the same stretch of corridor) and corridor width (and the fins' depth, where
/// there are fins) by each of `geometry` (default 0.9, 1.1), and the beacon row stretched
/// about the start (which also moves its end) by each of `stretch` (default none). Writes the
/// folder
/// `tomslam robustness --out DIR` writes (`robustness.json`, `robustness.md`,
/// `robustness.{png,svg}`) and returns `robustness.json` as a dict.
///
/// `w0_quantile`: the model-error bound rule (default: the scenario's `[fit] w0_quantile`).
/// `floor_check`: also refit with the power laws' floor at this p and record whether a law
/// from the start remains (`None` skips it).
/// `collections`: independent collections (fits and laws) per point, from collection seeds
/// `seed`, `seed + 1`, …; the interval then comes from a bootstrap over collections and seeds.
/// `hysteresis_sweep`: also run the reproduction's hysteresis sweep at every point and report
/// its fastest setting with no decision step over delta (`best_hysteresis`).
/// `planner`: also run the receding-horizon covariance planner at every point (`planner`).
/// `standing_start`: also run each point's DP law after this many rotations on the spot at
/// the start (`dp_standing_start`, with a verdict of its own); 0 leaves it out.
#[pyfunction]
#[pyo3(signature = (scenario=None, *, out=PathBuf::from("robustness-out"), runs=40, seed=1,
    noise=None, geometry=None, stretch=None, w0_quantile=None, floor_check=Some(LOW_FLOOR), collections=1,
    hysteresis_sweep=false, planner=false, standing_start=2),
    text_signature = "(scenario=None, *, out='robustness-out', runs=40, seed=1, noise=None, geometry=None, stretch=None, w0_quantile=None, floor_check=0.0001, collections=1, hysteresis_sweep=False, planner=False, standing_start=2)")]
#[allow(clippy::too_many_arguments)] // keyword arguments of a Python function
fn robustness(
    py: Python<'_>,
    scenario: Option<&Bound<'_, PyAny>>,
    out: PathBuf,
    runs: usize,
    seed: u64,
    noise: Option<Vec<f64>>,
    geometry: Option<Vec<f64>>,
    stretch: Option<Vec<f64>>,
    w0_quantile: Option<f64>,
    floor_check: Option<f64>,
    collections: usize,
    hysteresis_sweep: bool,
    planner: bool,
    standing_start: usize,
) -> PyResult<Py<PyAny>> {
    let inputs = crate::outdir::inputs(crate::outdir::scenario_file(scenario));
    let scenario = scenario_arg_or(scenario, Scenario::paper)?;
    let config = RobustnessRequest {
        runs,
        seed,
        noise,
        geometry,
        stretch,
        w0_quantile,
        floor_check,
        collections,
        hysteresis_sweep,
        planner,
        standing_start,
    }
    .config(&scenario)
    .map_err(|e| match e.field {
        "floor_check" => Failure::from(e).append(", or None to skip the check"),
        _ => Failure::from(e),
    })?;
    crate::outdir::check_folder("out =", &out, &inputs)?;
    let result = crate::detached(py, || {
        let result = run_robustness(&scenario, &config, &tomslam::progress::Silent)?;
        crate::outdir::write_folder("out =", &out, &inputs, |dir| {
            Ok(tomslam::report::robustness::write_robustness(&result, dir)?)
        })?;
        Ok(result)
    })?;
    Ok(to_python(py, &result)?.unbind())
}

/// Adds the function to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(robustness, m)?)
}
