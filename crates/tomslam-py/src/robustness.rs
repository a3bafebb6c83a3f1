//! `tomslam.robustness`: the paper's whole method at points around a scenario, as
//! `tomslam robustness` runs it.

use crate::errors::Failure;
use crate::scenario::scenario_arg_or;
use pyo3::prelude::*;
use std::path::PathBuf;
use tomslam::model::fit::W0Rule;
use tomslam::pipeline::ReproduceConfig;
use tomslam::pipeline::robustness::{LOW_FLOOR, RobustnessConfig, robustness as run_robustness};
use tomslam::scenario::Scenario;

fn check_factors(field: &str, factors: &[f64]) -> Result<(), Failure> {
    if factors.len() > 20 {
        return Err(Failure::other(format!(
            "{field}: {} factors; give at most 20",
            factors.len()
        ))
        .with_field(field));
    }
    for (i, f) in factors.iter().enumerate() {
        if !(f.is_finite() && (0.1..=10.0).contains(f)) {
            return Err(
                Failure::other(format!("{field} = {f}: give factors between 0.1 and 10"))
                    .with_field(field),
            );
        }
        if factors[..i].contains(f) {
            return Err(Failure::other(format!(
                "{field}: the factor {f} is given twice; give each once"
            ))
            .with_field(field));
        }
    }
    Ok(())
}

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
    let scenario = scenario_arg_or(scenario, Scenario::paper)?;
    if !(1..=10_000).contains(&runs) {
        return Err(
            Failure::other(format!("runs = {runs}: give between 1 and 10000 seeds"))
                .with_field("runs")
                .into(),
        );
    }
    if standing_start > 100 {
        return Err(Failure::other(format!(
            "standing_start = {standing_start}: give at most 100 rotations"
        ))
        .with_field("standing_start")
        .into());
    }
    if !(1..=100).contains(&collections) {
        return Err(Failure::other(format!(
            "collections = {collections}: give between 1 and 100 collections per point"
        ))
        .with_field("collections")
        .into());
    }
    let mut reproduce = ReproduceConfig::full(&scenario, seed);
    let defaults = RobustnessConfig::new(reproduce.clone());
    let noise = noise.unwrap_or(defaults.noise_factors);
    let geometry = geometry.unwrap_or(defaults.geometry_factors);
    let stretch = stretch.unwrap_or(defaults.stretch_factors);
    check_factors("noise", &noise)?;
    check_factors("geometry", &geometry)?;
    check_factors("stretch", &stretch)?;
    reproduce.runs = runs;
    reproduce.bootstrap = 0;
    reproduce.two_models = false;
    if let Some(q) = w0_quantile {
        if !(0.0..=1.0).contains(&q) {
            return Err(Failure::other(format!(
                "w0_quantile = {q}: give a quantile between 0 and 1"
            ))
            .with_field("w0_quantile")
            .into());
        }
        reproduce.w0_rule = W0Rule::Quantile(q);
    }
    if let Some(f) = floor_check
        && !(f > 0.0 && f < scenario.task.delta)
    {
        return Err(Failure::other(format!(
            "floor_check = {f}: give a floor p between 0 and delta, or None"
        ))
        .with_field("floor_check")
        .into());
    }
    let config = RobustnessConfig {
        reproduce,
        noise_factors: noise,
        geometry_factors: geometry,
        stretch_factors: stretch,
        floor_check,
        collections,
        hysteresis_sweep,
        planner,
        standing_start,
    };
    let text = crate::detached(py, || {
        let result = run_robustness(&scenario, &config, &tomslam::progress::Silent)?;
        crate::outdir::write_folder(&out, |dir| {
            Ok(tomslam::report::robustness::write_robustness(&result, dir)?)
        })?;
        crate::outdir::read_back(&out, "robustness.json")
    })?;
    crate::outdir::json_loads(py, text)
}

/// Adds the function to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(robustness, m)?)
}
