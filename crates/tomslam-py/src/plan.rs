//! `tomslam.plan`: the open-loop minimum-time plan on the filter's covariance recursion,
//! checked against SLAM runs of the same plan, as `tomslam plan` computes it.

use crate::columns::{to_dict, to_python};
use crate::errors::{Failure, Kind};
use crate::scenario::scenario_arg;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;
use tomslam::plan::sampled::SearchChoice;
use tomslam::plan::{PlanOptions, PriorMap};
use tomslam::request::{PlanRequest, PlanRequestError};
use tomslam::scenario::Scenario;
use tomslam::study::plan::{PlanStudy, StudyError, study};

/// What `plan` computed: the library's study and its scenario.
struct Planned {
    scenario: Arc<Scenario>,
    study: PlanStudy,
}

impl Planned {
    fn action_names(&self) -> Vec<String> {
        self.study.action_names(&self.scenario)
    }
}

/// The result of `plan`: the outcome (`"optimal"`, `"budget"` with its gap to the proved
/// lower bound, or `"infeasible"`), the actions, the per-step prediction against the p that
/// SLAM realised for the same plan, and the summary of `plan.json`.
#[pyclass(name = "Plan", module = "tomslam", frozen)]
pub struct PyPlan {
    planned: Planned,
    /// One row per planned decision step (plus the final one): a dict of NumPy arrays with
    /// the columns of `plan.csv`: `step, action, time_s, d_m, heading, predicted_p,
    /// realised_p_mean, realised_p_min, realised_p_max`.
    #[pyo3(get)]
    steps: Py<PyDict>,
    /// The contents of `plan.json`: outcome, certificate, duration_s, lower_bound_s, gap_s,
    /// actions, the realised runs and the search report.
    #[pyo3(get)]
    summary: Py<PyAny>,
}

#[pymethods]
impl PyPlan {
    /// How the search ended: `"optimal"`, `"budget"`, `"infeasible"`, `"heuristic"` or `"sampled"`.
    #[getter]
    fn outcome(&self) -> &'static str {
        self.planned.study.report.outcome.kind()
    }

    /// The planned action names (empty when there is no plan).
    #[getter]
    fn actions(&self) -> Vec<String> {
        self.planned.action_names()
    }

    /// The plan's duration (s), or None when there is no plan.
    #[getter]
    fn duration_s(&self) -> Option<f64> {
        self.planned.study.found.as_ref().map(|p| p.duration_s)
    }

    /// The proved lower bound on the optimal duration (s).
    #[getter]
    fn lower_bound_s(&self) -> f64 {
        self.planned.study.report.lower_bound_s
    }

    /// The plan as a controller spec for `simulate` (`script:...`), or None without a plan.
    #[getter]
    fn script(&self) -> Option<String> {
        self.planned
            .study
            .found
            .as_ref()
            .map(|_| format!("script:{}", self.planned.action_names().join(",")))
    }

    /// Writes the folder `tomslam plan --out DIR` writes: `plan.csv`, `plan.json` and
    /// `plan.{png,svg}`. Returns the files.
    fn save(&self, py: Python<'_>, out: PathBuf) -> PyResult<Vec<PathBuf>> {
        let planned = &self.planned;
        Ok(crate::detached(py, || {
            crate::outdir::write_folder("out =", &out, &tomslam::output::Inputs::new(), |dir| {
                Ok(tomslam::report::plan::write_plan(
                    &planned.study,
                    &planned.scenario,
                    dir,
                )?)
            })
        })?)
    }

    fn __repr__(&self) -> String {
        let p = &self.planned.study;
        match &p.found {
            Some(plan) => format!(
                "<tomslam.Plan {}: {:.0} s, {} actions, lower bound {:.0} s, predicted max p = {:.5}>",
                p.report.outcome.kind(),
                plan.duration_s,
                plan.actions.len(),
                p.report.lower_bound_s,
                plan.max_p
            ),
            None => format!("<tomslam.Plan {}: no plan>", p.report.outcome.kind()),
        }
    }
}

/// Plans the minimum-time action sequence from the start on the filter's own covariance
/// recursion, as `tomslam plan` does, and runs it open loop in SLAM over `runs` seeds (run i
/// uses seed + i) for the realised p.
///
/// `margin`: the plan keeps the predicted p <= delta - margin (default 0.0003, the margin of
/// the `planner` controller). `map`: `"scenario"` (the
/// scenario's beacons are a prior map) or `"mapped"` (only beacons the filter has mapped;
/// conservative). `budget`: labels expanded before the search stops with the best plan and
/// its gap (deterministic). `search`: `"auto"` (the sampled search where the slowest forward
/// action driven all the way is predicted to pass delta - margin, else the exact search),
/// `"exact"` or `"sampled"` (excursion rules in lockstep on `particles` sampled futures).
/// Raises `PlanError` naming a bad option.
#[pyfunction(name = "plan")]
#[pyo3(signature = (scenario=None, *, margin=tomslam::plan::DEFAULT_MARGIN, map="scenario",
    budget=PlanOptions::default().max_expansions, search="auto",
    particles=tomslam::plan::sampled::DEFAULT_PARTICLES, runs=20, seed=1),
    text_signature = "(scenario=None, *, margin=0.0003, map='scenario', budget=1500, search='auto', particles=8, runs=20, seed=1)")]
#[allow(clippy::too_many_arguments)]
fn plan_fn(
    py: Python<'_>,
    scenario: Option<&Bound<'_, PyAny>>,
    margin: f64,
    map: &str,
    budget: usize,
    search: &str,
    particles: usize,
    runs: usize,
    seed: u64,
) -> PyResult<PyPlan> {
    let scenario = scenario_arg(scenario)?;
    let request = PlanRequest {
        margin,
        map: Failure::choice(
            Kind::Plan,
            "map",
            map,
            &[
                ("scenario", PriorMap::Scenario),
                ("mapped", PriorMap::Mapped),
            ],
        )?,
        budget,
        search: Failure::choice(Kind::Plan, "search", search, &SearchChoice::NAMES)?,
        particles,
        runs,
        seed,
    };
    let options = request.options(&scenario).map_err(|e| match e {
        PlanRequestError::Option(e) => Failure {
            kind: Kind::Plan,
            ..Failure::from(e)
        },
        PlanRequestError::Search(_) => Failure::new(Kind::Plan, e.to_string()),
    })?;
    let study = crate::detached(py, || {
        study(&scenario, options, runs, seed, &tomslam::progress::Silent).map_err(|e| match e {
            StudyError::Start(_) => Failure::new(Kind::Plan, e.to_string()),
            StudyError::Plan(p) => Failure::from(p).context("planning"),
            StudyError::Realise(m) => Failure::from(m).context("SLAM run of the plan failed"),
        })
    })?;
    let planned = Planned { scenario, study };
    Ok(PyPlan {
        steps: to_dict(py, tomslam::report::table::plan(&planned.study))?.unbind(),
        summary: to_python(py, &planned.study.summary(&planned.scenario))?.unbind(),
        planned,
    })
}

/// Adds the function and class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPlan>()?;
    m.add_function(wrap_pyfunction!(plan_fn, m)?)
}
