//! `tomslam.solve` and `tomslam.ControlLaw`: the minimal-time DP of Section III, as
//! `tomslam solve` runs it.

use crate::columns::{to_dict, to_python};
use crate::data::model_arg;
use crate::errors::{Failure, Kind};
use numpy::IntoPyArray;
use numpy::ndarray::Array2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use std::path::PathBuf;
use std::sync::Arc;
use tomslam::action::Heading;
use tomslam::dp::law::heading_str;
use tomslam::dp::paper::BeyondStart;
use tomslam::dp::summary::{SolveSettings, SolveSummary, Solver, solve_and_summarise};
use tomslam::dp::{ControlLaw, Problem};

/// A control law `u*(heading, p, d)` and its value function on the solver's grid, per heading.
///
/// `p_grid[h]` and `d_grid` are the axes; `value[h]` (s) and `action[h]` (an index into
/// `action_names`, -1 where there is no law: the destination, or states that cannot reach it
/// within delta) are 2-D arrays indexed `[i_p, j_d]`, for `h` in `headings`
/// (`"toward_goal"`, `"toward_start"`). `table` has the columns of `control_law.csv`.
/// Run the law in SLAM with `simulate(scenario, controller=law)`.
#[pyclass(name = "ControlLaw", module = "tomslam", frozen)]
pub struct PyControlLaw {
    /// The law.
    pub law: Arc<ControlLaw>,
    summary: SolveSummary,
}

fn heading_arg(h: &str) -> PyResult<Heading> {
    Heading::ALL
        .into_iter()
        .find(|x| heading_str(*x) == h)
        .ok_or_else(|| {
            Failure::other(format!(
                "heading `{h}`: give \"toward_goal\" or \"toward_start\""
            ))
            .with_field("heading")
            .into()
        })
}

impl PyControlLaw {
    /// A per-heading dict of 2-D arrays `[i_p, j_d]` of `cell(h, i, j)`.
    fn grids<'py, T: numpy::Element + Copy>(
        &self,
        py: Python<'py>,
        cell: impl Fn(Heading, usize, usize) -> T,
    ) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        let nd = self.law.d_nodes().len();
        for h in Heading::ALL {
            let np = self.law.p_nodes(h).len();
            let v: Vec<T> = (0..np)
                .flat_map(|i| (0..nd).map(move |j| (i, j)))
                .map(|(i, j)| cell(h, i, j))
                .collect();
            let a = Array2::from_shape_vec((np, nd), v)
                .map_err(|e| Failure::other(format!("law grid: {e}")))?;
            d.set_item(heading_str(h), a.into_pyarray(py))?;
        }
        Ok(d)
    }

    fn csv_bytes(&self) -> Result<Vec<u8>, Failure> {
        let mut csv = Vec::new();
        self.law.write_csv(&mut csv)?;
        Ok(csv)
    }
}

#[pymethods]
impl PyControlLaw {
    /// The headings, in table order.
    #[getter]
    fn headings(&self) -> Vec<&'static str> {
        Heading::ALL.into_iter().map(heading_str).collect()
    }

    /// The action names; `action` arrays index into them.
    #[getter]
    fn action_names(&self) -> Vec<String> {
        self.law.action_names().to_vec()
    }

    /// The p nodes per heading (1-D arrays).
    #[getter]
    fn p_grid<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for h in Heading::ALL {
            d.set_item(
                heading_str(h),
                self.law.p_nodes(h).to_vec().into_pyarray(py),
            )?;
        }
        Ok(d)
    }

    /// The d nodes (m), shared by both headings.
    #[getter]
    fn d_grid<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        self.law.d_nodes().to_vec().into_pyarray(py)
    }

    /// The value function V (s) per heading, 2-D `[i_p, j_d]`; inf where no law.
    #[getter]
    fn value<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.grids(py, |h, i, j| self.law.node_value(h, i, j))
    }

    /// The control law per heading, 2-D `[i_p, j_d]` of action indices; -1 where no law.
    #[getter]
    fn action<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.grids(py, |h, i, j| {
            self.law
                .node_action(h, i, j)
                .map_or(-1_i64, tomslam::report::table::int)
        })
    }

    /// The law as the columns of `control_law.csv`: heading, p, d, action (name, empty where
    /// none), value.
    #[getter]
    fn table<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        to_dict(py, tomslam::report::table::control_law(&self.law))
    }

    /// The solve's summary, as `summary.json` of `tomslam solve` (certified bracket or the
    /// paper solver's value, rollout on the model, timings).
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.summary)
    }

    /// The action name at a continuous state, or None where the law has none (the lookup the
    /// closed loop uses).
    #[pyo3(signature = (p, d_m, heading="toward_goal"))]
    fn lookup(&self, p: f64, d_m: f64, heading: &str) -> PyResult<Option<String>> {
        let h = heading_arg(heading)?;
        Ok(self
            .law
            .action(h, p, d_m)
            .map(|a| self.law.action_names()[a].clone()))
    }

    /// The table as `control_law.csv` text.
    fn to_csv(&self) -> PyResult<String> {
        Ok(String::from_utf8_lossy(&self.csv_bytes()?).into_owned())
    }

    /// Writes the folder `tomslam solve --out DIR` writes: `control_law.csv`,
    /// `summary.json`, `value.{png,svg}` and `policy.{png,svg}`. Returns the files.
    fn save(&self, py: Python<'_>, out: PathBuf) -> PyResult<Vec<PathBuf>> {
        Ok(crate::detached(py, || {
            crate::outdir::write_folder("out =", &out, &tomslam::output::Inputs::new(), |dir| {
                Ok(tomslam::report::solve::write_solve(
                    &self.law,
                    &self.summary,
                    dir,
                )?)
            })
        })?)
    }

    fn __repr__(&self) -> String {
        let s = &self.summary;
        let v = match (s.v_start_lower_s, s.v_start_upper_s, s.v_start_paper_s) {
            (Some(lo), Some(up), _) => format!("V(start) in [{lo}, {up}] s"),
            (_, _, Some(v)) => format!("V(start) ~ {v:.1} s"),
            _ => "no value".to_owned(),
        };
        format!(
            "<tomslam.ControlLaw {} solver, {}x{} grid, {v}, rollout {}>",
            s.solver, s.n_p, s.n_d, s.rollout_summary
        )
    }
}

/// Solves the minimal-time problem `min T` subject to `p_k <= delta` on an error-growth model,
/// as `tomslam solve` does, and returns the `ControlLaw` with its value function.
///
/// `model`: a `Model` (from `fit`), `"paper"` (the published model) or a JSON path.
/// `solver`: `"certified"` (upper and lower bounds; its law never violates delta on the
/// model) or `"paper"` (value iteration of Section III-C, no guarantee). `n_p`, `n_d`: grid
/// nodes (defaults as the command line: 2000 and an exact spacing for certified, 100 x 100
/// for paper). `delta`, `d0`, `p0` override the model's problem. `epsilon` is the paper
/// solver's tolerance (s) and `beyond_start` its convention for successors beyond the start
/// (`"clamp"`: the value at d0; `"forbid"`: inadmissible). `exact` also runs the exact oracle
/// from the start. Raises `SolveError` for a problem the solver cannot accept.
#[pyfunction]
#[pyo3(signature = (model=None, *, solver="certified", n_p=None, n_d=None, delta=None,
    d0=None, p0=None, epsilon=0.1, beyond_start="clamp", exact=false))]
#[allow(clippy::too_many_arguments)] // keyword arguments of a Python function
fn solve(
    py: Python<'_>,
    model: Option<&Bound<'_, PyAny>>,
    solver: &str,
    n_p: Option<usize>,
    n_d: Option<usize>,
    delta: Option<f64>,
    d0: Option<f64>,
    p0: Option<f64>,
    epsilon: f64,
    beyond_start: &str,
    exact: bool,
) -> PyResult<PyControlLaw> {
    let beyond_start = Failure::choice(
        Kind::Solve,
        "beyond_start",
        beyond_start,
        &[
            ("clamp", BeyondStart::Clamp),
            ("forbid", BeyondStart::Forbid),
        ],
    )?;
    let solver = Failure::choice(
        Kind::Solve,
        "solver",
        solver,
        &[("certified", Solver::Certified), ("paper", Solver::Paper)],
    )?;
    let (model_label, model) = match model.filter(|m| !m.is_none()) {
        None => (
            "paper".to_owned(),
            tomslam::model::Model::load(std::path::Path::new("paper")).map_err(Failure::from)?,
        ),
        Some(m) => (
            match m.cast::<PyString>() {
                Ok(s) => s.extract::<String>()?,
                Err(_) if m.cast::<crate::data::PyModel>().is_ok() => "tomslam.Model".to_owned(),
                Err(_) => m.str()?.extract::<String>()?,
            },
            model_arg(m)?,
        ),
    };
    let settings = SolveSettings {
        solver,
        n_p,
        n_d,
        epsilon,
        beyond_start,
        exact,
    };
    tomslam::request::check_solve(&settings).map_err(Failure::from)?;
    let (law, summary) = crate::detached(py, || -> Result<_, Failure> {
        let problem = Problem::from_model(model, delta, d0, p0)?;
        Ok(solve_and_summarise(
            &problem,
            &model_label,
            &settings,
            &tomslam::progress::Silent,
        )?)
    })?;
    Ok(PyControlLaw {
        law: Arc::new(law),
        summary,
    })
}

/// Adds the function and class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyControlLaw>()?;
    m.add_function(wrap_pyfunction!(solve, m)?)
}
