//! `tomslam.simulate`: one closed-loop mission, as `tomslam simulate` runs it.

use crate::columns::{Column, Table, int, to_dict, to_python};
use crate::errors::{Failure, Kind};
use crate::law::PyControlLaw;
use crate::scenario::scenario_arg;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;
use tomslam::control::LawController;
use tomslam::controllers::ControllerSpec;
use tomslam::dp::ControlLaw;
use tomslam::dp::law::heading_str;
use tomslam::mission::{MissionLog, RunOptions, ScanRecord, StepRecord, run_mission};
use tomslam::report::mission::{SCANS_HEADER, STEPS_HEADER};
use tomslam::scenario::Scenario;

/// The six `P_rr` columns, in CSV order, from the records' `pose_cov`.
fn cov_columns(table: &mut Table, names: &[&'static str], covs: Vec<[f64; 6]>) {
    for (k, name) in names.iter().enumerate() {
        table.push((name, Column::F64(covs.iter().map(|c| c[k]).collect())));
    }
}

/// `steps.csv` as columns.
pub fn steps_table(steps: &[StepRecord]) -> Table {
    let h = &STEPS_HEADER;
    let f = |g: fn(&StepRecord) -> f64| Column::F64(steps.iter().map(g).collect());
    let mut t: Table = vec![
        (
            h[0],
            Column::I64(steps.iter().map(|s| int(s.step)).collect()),
        ),
        (h[1], f(|s| s.time_s)),
        (
            h[2],
            Column::Str(steps.iter().map(|s| s.action.clone()).collect()),
        ),
        (h[3], f(|s| s.d_m)),
        (h[4], f(|s| s.p)),
        (
            h[5],
            Column::Str(
                steps
                    .iter()
                    .map(|s| heading_str(s.heading).to_owned())
                    .collect(),
            ),
        ),
        (h[6], f(|s| s.truth.x_m)),
        (h[7], f(|s| s.truth.y_m)),
        (h[8], f(|s| s.truth.heading_rad)),
        (h[9], f(|s| s.estimate.x_m)),
        (h[10], f(|s| s.estimate.y_m)),
        (h[11], f(|s| s.estimate.heading_rad)),
    ];
    cov_columns(&mut t, &h[12..], steps.iter().map(|s| s.pose_cov).collect());
    t
}

/// `scans.csv` as columns (`mean_nis` is NaN where the CSV cell is empty).
pub fn scans_table(scans: &[ScanRecord]) -> Table {
    let h = &SCANS_HEADER;
    let f = |g: fn(&ScanRecord) -> f64| Column::F64(scans.iter().map(g).collect());
    let mut t: Table = vec![
        (h[0], f(|s| s.time_s)),
        (h[1], f(|s| s.truth.x_m)),
        (h[2], f(|s| s.truth.y_m)),
        (h[3], f(|s| s.truth.heading_rad)),
        (h[4], f(|s| s.estimate.x_m)),
        (h[5], f(|s| s.estimate.y_m)),
        (h[6], f(|s| s.estimate.heading_rad)),
    ];
    cov_columns(
        &mut t,
        &h[7..13],
        scans.iter().map(|s| s.pose_cov).collect(),
    );
    t.push((
        h[13],
        Column::I64(scans.iter().map(|s| int(s.observed)).collect()),
    ));
    t.push((h[14], f(|s| s.mean_nis.unwrap_or(f64::NAN))));
    t
}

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

/// The controller of a `ControlLaw` object, as the library builds one for `law:FILE`: checked
/// against the scenario's actions, delta and d0 unless `force`; recovery backs up fastest
/// first.
fn law_controller(
    law: &Arc<ControlLaw>,
    scenario: &Scenario,
    force: bool,
) -> Result<Box<dyn tomslam::control::Controller>, Failure> {
    let spec = "ControlLaw";
    if !force {
        law.check_against(&scenario.actions, scenario.task.delta, scenario.d0_m())
            .map_err(|e| {
                Failure::new(
                    Kind::Controller,
                    format!(
                        "the control law does not fit the scenario (force=True uses it anyway): {e}"
                    ),
                )
            })?;
    }
    let speeds: Vec<f64> = scenario.actions.iter().map(|a| a.delta_d_m()).collect();
    let rank = Arc::new(move |i: usize, _p: f64| -speeds[i]);
    let c = LawController::new(
        law.clone(),
        &scenario.actions,
        rank,
        "DP law (tomslam.ControlLaw)",
    )
    .map_err(|e| Failure::new(Kind::Controller, format!("{spec}: {e}")))?;
    Ok(Box::new(c))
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
        ..crate::mcap::run_options(&scenario, seed, mcap.is_some() || bag.is_some())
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
            let law_file = crate::outdir::law_file(&spec);
            let inputs = crate::outdir::inputs(scenario_file.iter().chain(&law_file));
            crate::outdir::check_file(option, path, &inputs)?;
        }
    }
    let log = crate::detached(py, || {
        let mut c = match &law {
            None => ControllerSpec::parse(&spec, &scenario, force)?.make(),
            Some(law) => law_controller(law, &scenario, force)?,
        };
        let log = run_mission(&scenario, c.as_mut(), &options)
            .map_err(|e| Failure::from(e).context("mission failed"))?;
        if let Some(path) = &mcap {
            crate::mcap::write_file(path, &scenario, &log)?;
        }
        if let Some(path) = &bag {
            crate::mcap::write_bag_file(path, &scenario, &log)?;
        }
        Ok(log)
    })?;
    Ok(PySimulation {
        steps: to_dict(py, steps_table(&log.steps))?.unbind(),
        scans: to_dict(py, scans_table(&log.scans))?.unbind(),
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
