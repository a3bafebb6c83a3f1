//! `tomslam.simulate`: one closed-loop mission, as `tomslam simulate` runs it.

use crate::columns::{to_dict, to_python};
use crate::errors::Failure;
use crate::law::PyControlLaw;
use crate::scenario::scenario_arg;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;
use tomslam::controllers::ControllerSpec;
use tomslam::mission::{MissionLog, RunOptions, run_mission};
use tomslam::scenario::Scenario;

/// The result of `simulate`: the per-decision-step log, the per-scan log and the summary,
/// with the same columns and fields as `tomslam simulate`'s `steps.csv`, `scans.csv` and
/// `summary.json`.
#[pyclass(name = "Simulation", module = "tomslam", frozen)]
pub struct PySimulation {
    scenario: Arc<Scenario>,
    log: MissionLog,
    /// One row per decision step plus a final row without action: a dict of NumPy arrays,
    /// the columns of `steps.csv` (`step, time_s, action, d_m, p, heading, true_x_m, ...,
    /// P_phiphi`).
    #[pyo3(get)]
    steps: Py<PyDict>,
    /// One row per scan: a dict of NumPy arrays, the columns of `scans.csv` (`time_s`, true
    /// and estimated pose, the six entries of `P_rr`, `observed`, `mean_nis`; `mean_nis` is
    /// NaN where the CSV cell is empty).
    #[pyo3(get)]
    scans: Py<PyDict>,
    /// The summary, as in `summary.json`: controller, seed, outcome, reached, time_s, steps,
    /// rotations, max_p, max_p_scan, steps_over_delta, delta, final_d_m.
    #[pyo3(get)]
    summary: Py<PyAny>,
}

#[pymethods]
impl PySimulation {
    /// Writes the folder `tomslam simulate --out DIR` writes: `steps.csv`, `scans.csv`,
    /// `summary.json`, `map.{png,svg}` and `pose_error.{png,svg}`. The folder must be new,
    /// empty or an earlier tomslam output holding only the files it wrote (which are
    /// replaced). Returns the files.
    fn save(&self, py: Python<'_>, out: PathBuf) -> PyResult<Vec<PathBuf>> {
        let (scenario, log) = (&self.scenario, &self.log);
        Ok(crate::detached(py, || {
            crate::outdir::write_folder("out =", &out, &tomslam::output::Inputs::new(), |dir| {
                Ok(tomslam::report::mission::write_run(scenario, log, dir)?)
            })
        })?)
    }

    /// Whether the destination was reached.
    #[getter]
    fn reached(&self) -> bool {
        self.log.summary.reached
    }

    /// Mission time (s): to the destination if reached, else when the run stopped.
    #[getter]
    fn time_s(&self) -> f64 {
        self.log.summary.time_s
    }

    fn __repr__(&self) -> String {
        let s = &self.log.summary;
        format!(
            "<tomslam.Simulation {} (seed {}): {}, {} steps, max p = {:.5} (delta = {}), {} steps with p > delta>",
            s.controller,
            s.seed,
            if s.reached {
                format!("reached in {:.1} s", s.time_s)
            } else {
                format!("not reached ({:.1} s)", s.time_s)
            },
            s.steps,
            s.max_p,
            s.delta,
            s.steps_over_delta
        )
    }
}

/// A controller: a spec string or a control law from `solve`.
#[derive(FromPyObject)]
pub enum ControllerArg<'py> {
    /// A spec (`tomslam::controllers`).
    Spec(String),
    /// A law from `solve`.
    Law(Bound<'py, PyControlLaw>),
}

/// Runs one closed-loop mission, as `tomslam simulate` does, and returns its logs.
///
/// `scenario`: a `Scenario`, an embedded name, a TOML path, or None for the corridor.
/// `controller`: a spec — `hysteresis` (the paper's heuristic), `hysteresis:SPEED,UPPER,LOWER`,
/// `script:fwd15*8,rotate,back15*4`, `law:DIR/control_law.csv`, `planner[:MARGIN]`,
/// `planner-mapped[:MARGIN]`, `excursion:NEW,REVISIT,BACK,LOWER[,MARGIN]` or
/// `turn-back:PARTICLES:EXCURSION` — or a `ControlLaw` from `solve`. `seed` seeds the motion and sensor noise (the same seed gives
/// the same arrays as the command line). `force` uses a `law:` table that does not fit the
/// scenario (a `law:` table or a `ControlLaw`). The noise scales multiply the variances the filter assumes (`filter_*`) or the
/// true noise (`truth_noise_scale`, 0 for a noise-free world); all 1 by default, as in the
/// command line. `mcap`: also write the run as an MCAP recording to this file (as
/// `tomslam simulate --mcap FILE`: the returns of every scan are recorded, so the run is the
/// command line's `--mcap` run). `bag`: also write the run as a ROS 2 bag to this file (as
/// `tomslam simulate --bag FILE`; read it back with `collect_from_bag`). Raises `ControllerError` for a bad spec and `MissionError`
/// if the run fails.
#[pyfunction]
#[pyo3(signature = (scenario=None, controller=ControllerArg::Spec("hysteresis".to_owned()), *,
    seed=1, force=false, filter_noise_scale=1.0, filter_sensor_noise_scale=1.0,
    truth_noise_scale=1.0, mcap=None, bag=None),
    text_signature = "(scenario=None, controller='hysteresis', *, seed=1, force=False, filter_noise_scale=1.0, filter_sensor_noise_scale=1.0, truth_noise_scale=1.0, mcap=None, bag=None)")]
#[allow(clippy::too_many_arguments)] // keyword arguments of a Python function
fn simulate(
    py: Python<'_>,
    scenario: Option<&Bound<'_, PyAny>>,
    controller: ControllerArg<'_>,
    seed: u64,
    force: bool,
    filter_noise_scale: f64,
    filter_sensor_noise_scale: f64,
    truth_noise_scale: f64,
    mcap: Option<PathBuf>,
    bag: Option<PathBuf>,
) -> PyResult<PySimulation> {
    let scenario_file = crate::outdir::scenario_file(scenario);
    let scenario = scenario_arg(scenario)?;
    let options = RunOptions {
        filter_noise_scale,
        filter_sensor_noise_scale,
        truth_noise_scale,
        ..RunOptions::simulate(&scenario, seed, mcap.is_some() || bag.is_some())
    };
    for (name, x) in [
        ("filter_noise_scale", filter_noise_scale),
        ("filter_sensor_noise_scale", filter_sensor_noise_scale),
        ("truth_noise_scale", truth_noise_scale),
    ] {
        if !(x.is_finite() && x >= 0.0) {
            return Err(Failure::other(format!(
                "{name} = {x}: give a finite factor >= 0 (1 = the scenario's noise)"
            ))
            .with_field(name)
            .into());
        }
    }
    let (spec, law) = match controller {
        ControllerArg::Spec(s) => (s, None),
        ControllerArg::Law(l) => (String::new(), Some(l.get().law.clone())),
    };
    for (option, path) in [("mcap =", &mcap), ("bag =", &bag)] {
        if let Some(path) = path {
            let law_file = tomslam::controllers::law_file(&spec);
            let inputs =
                crate::outdir::inputs(scenario_file.as_deref().into_iter().chain(law_file));
            crate::outdir::check_file(option, path, &inputs)?;
        }
    }
    let log = crate::detached(py, || {
        let mut c = match &law {
            None => ControllerSpec::parse(&spec, &scenario, force)?,
            Some(law) => {
                ControllerSpec::of_law(law.clone(), &scenario, force, "(tomslam.ControlLaw)")?
            }
        }
        .make();
        let log = run_mission(&scenario, c.as_mut(), &options)
            .map_err(|e| Failure::from(e).context("mission failed"))?;
        if let Some(path) = &mcap {
            tomslam::report::mcap::write_mcap_file(path, &scenario, &log)
                .map_err(|e| Failure::other(format!("mcap = {}: {e}", path.display())))?;
        }
        if let Some(path) = &bag {
            tomslam::bag::write_bag_file(path, &scenario, &log)
                .map_err(|e| Failure::other(format!("bag = {}: {e}", path.display())))?;
        }
        Ok(log)
    })?;
    Ok(PySimulation {
        steps: to_dict(py, tomslam::report::table::steps(&log.steps))?.unbind(),
        scans: to_dict(py, tomslam::report::table::scans(&log.scans))?.unbind(),
        summary: to_python(py, &log.summary)?.unbind(),
        scenario,
        log,
    })
}

/// Adds the function and class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PySimulation>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)
}

impl PySimulation {
    /// The steps dict (for `fit`).
    pub fn steps_dict<'py>(&self, py: Python<'py>) -> Bound<'py, PyDict> {
        self.steps.bind(py).clone()
    }
}
