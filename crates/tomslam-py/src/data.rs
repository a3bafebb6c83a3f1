//! `tomslam.collect`, `tomslam.fit` and `tomslam.Model`: logged transitions and the
//! error-growth models fitted to them, as `tomslam collect` and `tomslam fit` make them.

use crate::columns::{to_dict, to_python};
use crate::errors::{Failure, Kind};
use crate::scenario::scenario_arg;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyString};
use std::path::PathBuf;
use tomslam::model::fit::{FitOptions, FitReport, W0Rule, fit_model_with, read_fit_rows};
use tomslam::model::{Model, PMap};
use tomslam::report::table::{Column, Table};

/// An error-growth model: per action its kinematics, the map `p_{k+1} = f_i(p_k)` (for a
/// fitted action `p + alpha * p**beta` above a floor) and the model-error bound `w0`.
///
/// Make one with `fit(...)`, `Model.paper()` (the paper's published model, Section IV-A),
/// `Model.from_json(text)` or `Model.from_file(path)` (the JSON of `tomslam fit`). Models
/// are immutable and pickle.
#[pyclass(name = "Model", module = "tomslam", frozen)]
pub struct PyModel {
    /// The model.
    pub model: Model,
    report: Option<FitReport>,
}

impl PyModel {
    fn parse(text: &str) -> Result<Self, Failure> {
        Ok(Self {
            model: Model::from_json(text)?,
            report: None,
        })
    }
}

/// A model argument: a `Model`, the preset name `"paper"`, or a JSON file path (see
/// [`Model::load`]).
pub fn model_arg(obj: &Bound<'_, PyAny>) -> PyResult<Model> {
    if let Ok(m) = obj.cast::<PyModel>() {
        return Ok(m.get().model.clone());
    }
    let path: PathBuf = obj.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(
            "model: give a tomslam.Model, \"paper\" or a model JSON file path",
        )
    })?;
    Ok(Model::load(&path).map_err(Failure::from)?)
}

#[pymethods]
impl PyModel {
    /// The paper's published model (Section IV-A): nine actions, delta = 0.015, d0 = 26 m.
    #[staticmethod]
    fn paper() -> PyResult<Self> {
        Ok(Self {
            model: Model::preset("paper").map_err(Failure::from)?,
            report: None,
        })
    }

    /// Parses and validates a model from JSON (the format `tomslam fit` writes).
    #[staticmethod]
    fn from_json(text: &str) -> PyResult<Self> {
        Ok(Self::parse(text)?)
    }

    /// Reads a model JSON file.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        Ok(Self {
            model: Model::from_file(&path).map_err(Failure::from)?,
            report: None,
        })
    }

    /// The model as pretty JSON (what `tomslam fit --out model.json` writes).
    fn to_json(&self) -> String {
        self.model.to_json()
    }

    /// The model as a dict (the JSON's structure).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        to_python(py, &self.model)
    }

    /// Writes the model JSON to `path`.
    fn save(&self, path: PathBuf) -> PyResult<()> {
        tomslam::report::write_atomic(&path, self.model.to_json().as_bytes())
            .map_err(Failure::from)?;
        Ok(())
    }

    /// The action names, in model order.
    #[getter]
    fn action_names(&self) -> Vec<String> {
        self.model.action_names()
    }

    /// One row per action, as a dict of NumPy arrays: `action`, `kind` (`power_law`,
    /// `identity` or `tabulated`), `alpha`, `beta`, `p_floor` (NaN unless a power law), `w0`
    /// and `w1` (the model-error bound `w0 + w1 p`).
    #[getter]
    fn coefficients<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let a = &self.model.actions;
        let power = |k: usize| -> Vec<f64> {
            a.iter()
                .map(|m| match m.p_map {
                    PMap::PowerLaw {
                        alpha,
                        beta,
                        p_floor,
                        ..
                    } => [alpha, beta, p_floor][k],
                    _ => f64::NAN,
                })
                .collect()
        };
        let kind = |m: &PMap| match m {
            PMap::Identity => "identity",
            PMap::PowerLaw { .. } => "power_law",
            PMap::Tabulated { .. } => "tabulated",
        };
        let table: Table = vec![
            ("action", Column::Str(self.model.action_names())),
            (
                "kind",
                Column::Str(a.iter().map(|m| kind(&m.p_map).to_owned()).collect()),
            ),
            ("alpha", Column::F64(power(0))),
            ("beta", Column::F64(power(1))),
            ("p_floor", Column::F64(power(2))),
            ("w0", Column::F64(a.iter().map(|m| m.w0).collect())),
            ("w1", Column::F64(a.iter().map(|m| m.w1).collect())),
        ];
        to_dict(py, table)
    }

    /// `w0` per action name: the bound on the model error of eq. (10).
    #[getter]
    fn w0(&self) -> Vec<(String, f64)> {
        self.model
            .actions
            .iter()
            .map(|m| (m.action.name.clone(), m.w0))
            .collect()
    }

    /// For a fitted model, the fit report as `tomslam fit` writes it to `<stem>.fit.json`
    /// (per action: rows, the power-law fit with standard errors and 95 % intervals, w0, the
    /// data); None for a model that was not fitted here.
    #[getter]
    fn fit_report<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.report.as_ref().map(|r| to_python(py, r)).transpose()
    }

    /// `f_i(p)` for the action named `action`: the model's next error bound from `p`.
    fn next_p(&self, action: &str, p: f64) -> PyResult<f64> {
        let i = self.model.action_index(action).ok_or_else(|| {
            Failure::new(
                Kind::Model,
                format!(
                    "unknown action `{action}`; the model's actions are {}",
                    self.model.action_names().join(", ")
                ),
            )
        })?;
        Ok(self.model.actions[i].p_map.eval(p))
    }

    fn __repr__(&self) -> String {
        let fitted = self
            .report
            .as_ref()
            .map_or(0, |r| r.actions.iter().filter(|a| a.fit.is_some()).count());
        format!(
            "<tomslam.Model {} actions ({}){}>",
            self.model.actions.len(),
            self.model.action_names().join(", "),
            if self.report.is_some() {
                format!(", {fitted} fitted")
            } else {
                String::new()
            }
        )
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyModel>()
            .is_ok_and(|o| o.get().model == self.model)
    }

    /// Pickles as its JSON.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        Ok((
            slf.get_type().getattr("from_json")?,
            (slf.get().model.to_json(),),
        ))
    }
}

/// Runs the data-collection protocol of the scenario's `[collect]` table, as `tomslam collect`
/// does, and returns the transitions as a dict of NumPy arrays with the columns of its CSV:
/// `action, p_k, p_k1, d_k, heading, run, seed, step, d_min_m` (the furthest point reached
/// so far, as a distance to the destination; NaN where unknown). Edit the protocol with
/// `scenario.with_changes({"collect": {...}})`.
#[pyfunction]
#[pyo3(signature = (scenario=None, *, seed=1))]
fn collect<'py>(
    py: Python<'py>,
    scenario: Option<&Bound<'py, PyAny>>,
    seed: u64,
) -> PyResult<Bound<'py, PyDict>> {
    let scenario = scenario_arg(scenario)?;
    let rows = crate::detached(py, || {
        Ok(tomslam::collect::collect(
            &scenario,
            &scenario.collect,
            seed,
            &tomslam::progress::Silent,
        )?)
    })?;
    transitions_dict(py, &rows)
}

/// Transitions as a dict of NumPy arrays with the columns of `tomslam collect`'s CSV.
fn transitions_dict<'py>(
    py: Python<'py>,
    rows: &[tomslam::collect::Transition],
) -> PyResult<Bound<'py, PyDict>> {
    to_dict(py, tomslam::report::table::transitions(rows))
}

/// Reads a ROS 2 bag (one MCAP file with CDR messages, uncompressed) as `tomslam collect
/// --from-bag` does, and returns its transitions as a dict of NumPy arrays with the columns
/// of `collect` (`run` 0, `seed` 0): the SLAM pose with covariance on `pose_topic`
/// (`geometry_msgs/msg/PoseWithCovarianceStamped` or `nav_msgs/msg/Odometry`; `pose_type`
/// requires one), the velocity commands (`geometry_msgs/msg/Twist` on `cmd_topic`) or the
/// action names (`std_msgs/msg/String` on `action_topic`) cut into the scenario's actions
/// within `speed_tolerance` (relative) and `stamp_tolerance` (s); `distance` is
/// `"commanded"`, `"path"` or `"arc-length"` (by default the scenario's
/// `mission.distance`). Raises `TomslamError` naming the topic or message for a bag that
/// cannot serve (a missing topic, no or zero covariance, stamps going back, a truncated
/// file).
#[pyfunction]
#[pyo3(signature = (bag, scenario=None, *, pose_topic="/pose".to_owned(), pose_type=None,
    cmd_topic="/cmd_vel".to_owned(), action_topic=None, speed_tolerance=0.05,
    stamp_tolerance=0.05, distance=None),
    text_signature = "(bag, scenario=None, *, pose_topic='/pose', pose_type=None, cmd_topic='/cmd_vel', action_topic=None, speed_tolerance=0.05, stamp_tolerance=0.05, distance=None)")]
#[allow(clippy::too_many_arguments)]
fn collect_from_bag<'py>(
    py: Python<'py>,
    bag: PathBuf,
    scenario: Option<&Bound<'py, PyAny>>,
    pose_topic: String,
    pose_type: Option<String>,
    cmd_topic: String,
    action_topic: Option<String>,
    speed_tolerance: f64,
    stamp_tolerance: f64,
    distance: Option<String>,
) -> PyResult<Bound<'py, PyDict>> {
    use tomslam::bag::{BagDistance, BagOptions, CommandSource};
    let scenario = scenario_arg(scenario)?;
    let options = BagOptions {
        pose_topic,
        pose_type,
        commands: match action_topic {
            Some(t) => CommandSource::Labels(t),
            None => CommandSource::Twist(cmd_topic),
        },
        speed_tolerance,
        stamp_tolerance_s: stamp_tolerance,
        distance: distance
            .as_deref()
            .map(str::parse::<BagDistance>)
            .transpose()
            .map_err(|e| Failure::other(e.to_string()).with_field("distance"))?,
        run: 0,
    };
    let found = crate::detached(py, || {
        let bytes = tomslam::bag::read_file(&bag).map_err(|e| Failure::other(e.to_string()))?;
        tomslam::bag::transitions_from_bag(&bytes, &scenario, &options)
            .map_err(|e| Failure::other(format!("{}: {e}", bag.display())))
    })?;
    transitions_dict(py, &found.transitions)
}

/// One cell of a column, as the CSV text `read_fit_rows` parses.
fn cell(item: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(s) = item.cast::<PyString>() {
        return s.extract::<String>();
    }
    if item.is_instance_of::<PyInt>() && !item.is_instance_of::<PyBool>() {
        return Ok(item.extract::<i64>()?.to_string());
    }
    if item.is_instance_of::<PyFloat>() {
        return Ok(item.extract::<f64>()?.to_string());
    }
    item.str()?.extract::<String>()
}

/// A dict of columns as CSV bytes (so that the library's layout detection and row-naming
/// checks apply to it exactly as to a file).
fn columns_csv(d: &Bound<'_, PyDict>) -> Result<Vec<u8>, PyErr> {
    let numpy = d.py().import("numpy")?;
    let mut names = Vec::new();
    let mut cols: Vec<Vec<String>> = Vec::new();
    for (k, v) in d.iter() {
        let name: String = k.str()?.extract()?;
        let list = numpy
            .call_method1("asarray", (v,))?
            .call_method0("tolist")?;
        let cells = list
            .try_iter()
            .map_err(|_| {
                Failure::new(
                    Kind::Model,
                    format!("column `{name}`: give a 1-D array or list"),
                )
                .with_field(name.clone())
            })?
            .map(|x| x.and_then(|x| cell(&x)))
            .collect::<PyResult<Vec<String>>>()?;
        if let Some(first) = cols.first()
            && first.len() != cells.len()
        {
            return Err(Failure::new(
                Kind::Model,
                format!(
                    "column `{name}` has {} rows, column `{}` has {}; give columns of equal length",
                    cells.len(),
                    names[0],
                    first.len()
                ),
            )
            .with_field(name)
            .into());
        }
        names.push(name);
        cols.push(cells);
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&names).map_err(Failure::from)?;
    for i in 0..cols.first().map_or(0, Vec::len) {
        w.write_record(cols.iter().map(|c| c[i].as_str()))
            .map_err(Failure::from)?;
    }
    Ok(w.into_inner()
        .map_err(|e| Failure::other(format!("formatting CSV: {e}")))?)
}

/// The data argument of `fit` as CSV bytes and a name for messages.
fn fit_data(data: &Bound<'_, PyAny>) -> PyResult<(Vec<u8>, String)> {
    if let Ok(sim) = data.cast::<crate::mission::PySimulation>() {
        let steps = sim.get().steps_dict(data.py());
        return Ok((columns_csv(&steps)?, "the simulation's steps".to_owned()));
    }
    if let Ok(d) = data.cast::<PyDict>() {
        return Ok((columns_csv(d)?, "the transitions".to_owned()));
    }
    let path: PathBuf = data.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(
            "data: give a dict of columns (as collect() returns), a Simulation, or a CSV file path",
        )
    })?;
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(
        &mut tomslam::input::open_bounded(&path, tomslam::input::MAX_TABLE_BYTES)
            .map_err(|e| Failure::new(Kind::Model, e.to_string()))?,
        &mut bytes,
    )
    .map_err(|e| Failure::new(Kind::Model, format!("reading {}: {e}", path.display())))?;
    Ok((bytes, path.display().to_string()))
}

/// Fits `p_{k+1} = p_k + alpha * |p_k|**beta` per action by Levenberg–Marquardt, as
/// `tomslam fit` does, and returns the `Model` (its `fit_report` holds the fit).
///
/// `data`: the transitions as a dict of columns (`collect()`'s, or any dict with `action,
/// p_k, p_next` or `p_k1`), a `Simulation` or its `steps` dict (consecutive decision steps
/// give the transitions), or a CSV file path in either layout. `base` ("paper", a `Model` or
/// a JSON path) gives the kinematics; actions without rows keep its maps. Rows with `p_k`
/// below `p_floor` are not fitted. `w0_quantile` takes `w0` as that quantile (0..1) of the
/// absolute residuals instead of their largest. `weighting` (`"uniform"` or `"relative"`),
/// `floor` (`"paper"` or `"continuous"`) and `bound` (`"constant"`, `"forward_proportional"`
/// or `"forward_margin"`) are the choices of a scenario's `[fit]` section, by the same names.
/// Raises `ModelError` naming the row (`.row`) for bad data, `ValueError` for an unknown
/// choice.
#[pyfunction]
#[pyo3(signature = (data, *, base=None, p_floor=tomslam::model::PAPER_P_FLOOR, w0_quantile=None,
    weighting="uniform", floor="paper", bound="constant"),
    text_signature = "(data, *, base=None, p_floor=0.0005, w0_quantile=None, weighting='uniform', floor='paper', bound='constant')")]
#[allow(clippy::too_many_arguments)]
fn fit(
    py: Python<'_>,
    data: &Bound<'_, PyAny>,
    base: Option<&Bound<'_, PyAny>>,
    p_floor: f64,
    w0_quantile: Option<f64>,
    weighting: &str,
    floor: &str,
    bound: &str,
) -> PyResult<PyModel> {
    let options = FitOptions {
        p_floor,
        w0_rule: w0_quantile.map_or(W0Rule::MaxAbs, W0Rule::Quantile),
        weighting: choice("weighting", weighting)?,
        floor: choice("floor", floor)?,
        bound: choice("bound", bound)?,
    };
    tomslam::request::check_fit(&options).map_err(Failure::from)?;
    let base = match base {
        Some(b) => model_arg(b)?,
        None => Model::preset("paper").map_err(Failure::from)?,
    };
    let (bytes, what) = fit_data(data)?;
    let (model, report) = crate::detached(py, || {
        let (rows, _) =
            read_fit_rows(bytes.as_slice()).map_err(|e| Failure::from(e).context(&what))?;
        fit_model_with(&base, &rows, &options)
            .map_err(|e| Failure::from(e).context(&format!("fitting {what}")))
    })?;
    Ok(PyModel {
        model,
        report: Some(report),
    })
}

/// One of a `[fit]` choice's names (as in scenario TOML), or a `ValueError` naming the option.
fn choice<T: serde::de::DeserializeOwned>(option: &str, name: &str) -> PyResult<T> {
    serde_json::from_value(serde_json::Value::String(name.to_owned()))
        .map_err(|e| pyo3::exceptions::PyValueError::new_err(format!("{option} = {name:?}: {e}")))
}

/// Adds the functions and class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyModel>()?;
    m.add_function(wrap_pyfunction!(collect, m)?)?;
    m.add_function(wrap_pyfunction!(collect_from_bag, m)?)?;
    m.add_function(wrap_pyfunction!(fit, m)?)
}
