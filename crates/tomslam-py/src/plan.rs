//! `tomslam.plan`: the open-loop minimum-time plan on the filter's covariance recursion,
//! checked against SLAM runs of the same plan, as `tomslam plan` computes it.

use crate::columns::{Column, Table, int, to_dict, to_python};
use crate::errors::{Failure, Kind};
use crate::scenario::scenario_arg;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use serde::Serialize;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;
use tomslam::dp::law::heading_str;
use tomslam::plan::{
    Plan, PlanOptions, PlanOutcome, PlanReport, PlanState, PriorMap, Realisation, plan, realise,
};
use tomslam::report::plot::plan::PlanFigure;
use tomslam::scenario::Scenario;

/// `plan.json` of `tomslam plan`, field for field.
#[derive(Serialize)]
struct PlanJson<'a> {
    scenario: &'a str,
    outcome: &'static str,
    certificate: String,
    duration_s: Option<f64>,
    lower_bound_s: f64,
    gap_s: Option<f64>,
    actions: Vec<String>,
    delta: f64,
    margin: f64,
    prior_map: bool,
    map: &'static str,
    budget: usize,
    planning_wall_time_s: f64,
    runs: usize,
    seed: u64,
    realised_reached: usize,
    realised_max_p: Option<f64>,
    realised_steps_over_delta: usize,
    report: &'a PlanReport,
}

/// What `plan` computed.
struct Planned {
    scenario: Arc<Scenario>,
    options: PlanOptions,
    seed: u64,
    report: PlanReport,
    wall_s: f64,
    found: Option<Plan>,
    realised: Option<Realisation>,
    /// Per planned step: realised mean, min and max of p (NaN where no run got there).
    stats: Vec<[f64; 3]>,
}

impl Planned {
    fn runs(&self) -> usize {
        self.realised.as_ref().map_or(0, |r| r.runs)
    }

    fn json(&self) -> PlanJson<'_> {
        let (certificate, gap_s) = match &self.report.outcome {
            PlanOutcome::Optimal { .. } => (
                "optimal over the action lattice for the predicted covariance".to_owned(),
                Some(0.0),
            ),
            PlanOutcome::Infeasible => (
                "no action sequence keeps the predicted p within δ − margin (search exhausted)"
                    .to_owned(),
                None,
            ),
            PlanOutcome::Budget { gap_s, .. } => (
                format!(
                    "budget of {} expansions reached; the best plan is within the gap of the optimum",
                    self.options.max_expansions
                ),
                *gap_s,
            ),
            PlanOutcome::Heuristic { .. } => ("heuristic (beam) search: no proof".to_owned(), None),
        };
        PlanJson {
            scenario: &self.scenario.name,
            outcome: self.report.outcome.kind(),
            certificate,
            duration_s: self.found.as_ref().map(|p| p.duration_s),
            lower_bound_s: self.report.lower_bound_s,
            gap_s,
            actions: self.action_names(),
            delta: self.scenario.task.delta,
            margin: self.options.margin,
            prior_map: self.options.prior_map == PriorMap::Scenario,
            map: self.options.prior_map.as_str(),
            budget: self.options.max_expansions,
            planning_wall_time_s: self.wall_s,
            runs: self.runs(),
            seed: self.seed,
            realised_reached: self.realised.as_ref().map_or(0, |r| r.reached),
            realised_max_p: self.realised.as_ref().and_then(|r| r.max_p),
            realised_steps_over_delta: self.realised.as_ref().map_or(0, |r| r.steps_over_delta),
            report: &self.report,
        }
    }

    fn action_names(&self) -> Vec<String> {
        self.found.as_ref().map_or_else(Vec::new, |p| {
            p.actions
                .iter()
                .map(|&a| self.scenario.actions[a].name.clone())
                .collect()
        })
    }

    /// `plan.csv` as columns.
    fn table(&self) -> Table {
        let steps = self.found.as_ref().map_or(&[][..], |p| p.steps.as_slice());
        let steps = &steps[..steps.len().min(self.stats.len())];
        let st = |k: usize| Column::F64(self.stats[..steps.len()].iter().map(|s| s[k]).collect());
        vec![
            (
                "step",
                Column::I64(steps.iter().map(|s| int(s.step)).collect()),
            ),
            (
                "action",
                Column::Str(steps.iter().map(|s| s.action.clone()).collect()),
            ),
            (
                "time_s",
                Column::F64(steps.iter().map(|s| s.time_s).collect()),
            ),
            ("d_m", Column::F64(steps.iter().map(|s| s.d_m).collect())),
            (
                "heading",
                Column::Str(
                    steps
                        .iter()
                        .map(|s| heading_str(s.heading).to_owned())
                        .collect(),
                ),
            ),
            (
                "predicted_p",
                Column::F64(steps.iter().map(|s| s.p).collect()),
            ),
            ("realised_p_mean", st(0)),
            ("realised_p_min", st(1)),
            ("realised_p_max", st(2)),
        ]
    }

    fn figure(&self) -> Option<PlanFigure> {
        let p = self.found.as_ref()?;
        let delta = self.scenario.task.delta;
        Some(PlanFigure {
            title: format!(
                "{}: open-loop plan, {:.0} s ({}{}), predicted vs realised p",
                self.scenario.name,
                p.duration_s,
                self.report.outcome.kind(),
                if self.options.prior_map == PriorMap::Scenario {
                    ", prior map"
                } else {
                    ""
                }
            ),
            predicted: p.steps.iter().map(|s| s.p).collect(),
            realised_mean: self.stats.iter().map(|s| s[0]).collect(),
            realised_min: self.stats.iter().map(|s| s[1]).collect(),
            realised_max: self.stats.iter().map(|s| s[2]).collect(),
            runs: self.runs(),
            delta,
            limit: delta - self.options.margin,
        })
    }

    /// The CSV bytes of `plan.csv`, as the command line writes them.
    fn csv(&self) -> Result<Vec<u8>, Failure> {
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record([
            "step",
            "action",
            "time_s",
            "d_m",
            "heading",
            "predicted_p",
            "realised_p_mean",
            "realised_p_min",
            "realised_p_max",
        ])?;
        if let Some(p) = &self.found {
            for (s, st) in p.steps.iter().zip(&self.stats) {
                w.write_record([
                    s.step.to_string(),
                    s.action.clone(),
                    s.time_s.to_string(),
                    s.d_m.to_string(),
                    heading_str(s.heading).to_owned(),
                    s.p.to_string(),
                    st[0].to_string(),
                    st[1].to_string(),
                    st[2].to_string(),
                ])?;
            }
        }
        w.into_inner()
            .map_err(|e| Failure::other(format!("formatting plan.csv: {e}")))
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
    /// How the search ended: `"optimal"`, `"budget"`, `"infeasible"` or `"heuristic"`.
    #[getter]
    fn outcome(&self) -> &'static str {
        self.planned.report.outcome.kind()
    }

    /// The planned action names (empty when there is no plan).
    #[getter]
    fn actions(&self) -> Vec<String> {
        self.planned.action_names()
    }

    /// The plan's duration (s), or None when there is no plan.
    #[getter]
    fn duration_s(&self) -> Option<f64> {
        self.planned.found.as_ref().map(|p| p.duration_s)
    }

    /// The proved lower bound on the optimal duration (s).
    #[getter]
    fn lower_bound_s(&self) -> f64 {
        self.planned.report.lower_bound_s
    }

    /// The plan as a controller spec for `simulate` (`script:...`), or None without a plan.
    #[getter]
    fn script(&self) -> Option<String> {
        self.planned
            .found
            .as_ref()
            .map(|_| format!("script:{}", self.planned.action_names().join(",")))
    }

    /// Writes the folder `tomslam plan --out DIR` writes: `plan.csv`, `plan.json` and
    /// `plan.{png,svg}`. Returns the files.
    fn save(&self, py: Python<'_>, out: PathBuf) -> PyResult<Vec<PathBuf>> {
        let planned = &self.planned;
        Ok(crate::detached(py, || {
            crate::outdir::write_folder(&out, |dir| {
                use tomslam::report::write_atomic;
                let csv = dir.join("plan.csv");
                write_atomic(&csv, &planned.csv()?)?;
                let json = dir.join("plan.json");
                let text = serde_json::to_string_pretty(&planned.json())
                    .map_err(|e| Failure::other(e.to_string()))?;
                write_atomic(&json, text.as_bytes())?;
                let mut files = vec![csv, json];
                if let Some(fig) = planned.figure() {
                    files.extend(tomslam::report::plot::save(&fig, &dir.join("plan"))?);
                }
                Ok(files)
            })
        })?)
    }

    fn __repr__(&self) -> String {
        let p = &self.planned;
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
/// `margin`: the plan keeps the predicted p <= delta - margin. `map`: `"scenario"` (the
/// scenario's beacons are a prior map) or `"mapped"` (only beacons the filter has mapped;
/// conservative). `budget`: labels expanded before the search stops with the best plan and
/// its gap (deterministic). Raises `PlanError` naming a bad option.
#[pyfunction(name = "plan")]
#[pyo3(signature = (scenario=None, *, margin=0.0, map="scenario",
    budget=PlanOptions::default().max_expansions, runs=20, seed=1),
    text_signature = "(scenario=None, *, margin=0.0, map='scenario', budget=1500, runs=20, seed=1)")]
fn plan_fn(
    py: Python<'_>,
    scenario: Option<&Bound<'_, PyAny>>,
    margin: f64,
    map: &str,
    budget: usize,
    runs: usize,
    seed: u64,
) -> PyResult<PyPlan> {
    let scenario = scenario_arg(scenario)?;
    let prior_map = Failure::choice(
        Kind::Plan,
        "map",
        map,
        &[
            ("scenario", PriorMap::Scenario),
            ("mapped", PriorMap::Mapped),
        ],
    )?;
    let options = PlanOptions {
        margin,
        prior_map,
        max_expansions: budget,
        ..PlanOptions::default()
    };
    let planned = crate::detached(py, || run_plan(scenario, options, runs, seed))?;
    Ok(PyPlan {
        steps: to_dict(py, planned.table())?.unbind(),
        summary: to_python(py, &planned.json())?.unbind(),
        planned,
    })
}

fn run_plan(
    scenario: Arc<Scenario>,
    options: PlanOptions,
    runs: usize,
    seed: u64,
) -> Result<Planned, Failure> {
    let start = PlanState::start(&scenario)
        .map_err(|e| Failure::new(Kind::Plan, format!("building the start state: {e}")))?;
    let t0 = Instant::now();
    let report = plan(&scenario, &start, &options, None)
        .map_err(|e| Failure::from(e).context("planning"))?;
    let wall_s = t0.elapsed().as_secs_f64();
    let found = report.outcome.plan().cloned();
    let realised = match &found {
        Some(p) => Some(
            realise(
                &scenario,
                &p.actions,
                runs,
                seed,
                &tomslam::progress::Silent,
            )
            .map_err(|e| Failure::from(e).context("SLAM run of the plan failed"))?,
        ),
        None => None,
    };
    let stats: Vec<[f64; 3]> = match (&found, &realised) {
        (Some(p), Some(r)) => (0..p.steps.len())
            .map(|k| r.p_mean_min_max.get(k).copied().unwrap_or([f64::NAN; 3]))
            .collect(),
        _ => Vec::new(),
    };
    Ok(Planned {
        scenario,
        options,
        seed,
        report,
        wall_s,
        found,
        realised,
        stats,
    })
}

/// Adds the function and class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyPlan>()?;
    m.add_function(wrap_pyfunction!(plan_fn, m)?)
}
