//! `tomslam.Scenario`: a validated scenario with the editable configuration it came from.

use crate::errors::{Failure, Kind};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::sync::Arc;
use tomslam::scenario::{EMBEDDED, Scenario, ScenarioConfig, ScenarioSource};

/// A validated scenario: the world (walls, beacons), the path, the robot, the sensor, the
/// action set, the error bound and its limit delta, the data-collection protocol and the
/// filter variant.
///
/// Make one with `Scenario.embedded("corridor")`, `Scenario.from_toml(text)`,
/// `Scenario.from_file(path)` or `Scenario.from_dict(d)`; edit a copy with
/// `s.with_changes({"sensor": {"fov_deg": 170}})`. Every constructor validates once, with
/// the library's rules: a bad value raises `ScenarioError` naming the field
/// (`err.field == "sensor.fov_deg"`). Omitted fields take the embedded corridor's values.
/// Scenarios are immutable, compare equal when their configurations are equal, and pickle.
#[pyclass(name = "Scenario", module = "tomslam", frozen)]
pub struct PyScenario {
    config: ScenarioConfig,
    /// The checked scenario, shared with computations.
    pub scenario: Arc<Scenario>,
}

impl PyScenario {
    /// Validates a configuration.
    pub fn from_config(config: ScenarioConfig) -> Result<Self, Failure> {
        let scenario = Arc::new(config.validate()?);
        Ok(Self { config, scenario })
    }

    fn parse_toml(text: &str) -> Result<Self, Failure> {
        Self::from_config(ScenarioConfig::from_toml_str(text)?)
    }

    /// The scenario `source` names, validated, with its configuration.
    fn load(source: ScenarioSource<'_>) -> Result<Self, Failure> {
        source
            .load_config()
            .map_err(Failure::from)
            .and_then(Self::from_config)
            .map_err(|f| f.context(&format!("scenario {source}")))
    }

    fn config_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        Ok(crate::columns::to_python(py, &self.config)?.cast_into::<PyDict>()?)
    }
}

/// Deserialises a configuration from Python objects, naming the path of a bad entry.
fn config_from_object(obj: &Bound<'_, PyAny>) -> Result<ScenarioConfig, Failure> {
    let mut de = pythonize::Depythonizer::from_object(obj);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        let inner = e.into_inner();
        if path == "." || path.is_empty() {
            Failure::new(Kind::Scenario, format!("invalid scenario: {inner}"))
        } else {
            Failure::new(
                Kind::Scenario,
                format!("invalid scenario: `{path}`: {inner}"),
            )
            .with_field(path)
        }
    })
}

/// Merges `changes` into `base` (a copy of the configuration as dicts): nested dicts merge,
/// anything else replaces, and a dotted key `"sensor.fov_deg"` is the nested one.
fn merge(base: &Bound<'_, PyDict>, changes: &Bound<'_, PyDict>) -> PyResult<()> {
    for (key, value) in changes.iter() {
        let key: String = key.extract()?;
        let (head, rest) = match key.split_once('.') {
            Some((h, r)) => (h.to_owned(), Some(r.to_owned())),
            None => (key, None),
        };
        let value = match rest {
            Some(r) => {
                let d = PyDict::new(base.py());
                d.set_item(r, value)?;
                d.into_any()
            }
            None => value,
        };
        let existing = base.get_item(&head)?;
        match (existing, value.cast::<PyDict>()) {
            (Some(old), Ok(new)) if old.is_instance_of::<PyDict>() => {
                let copy = old.cast::<PyDict>()?.copy()?;
                merge(&copy, new)?;
                base.set_item(&head, copy)?;
            }
            _ => base.set_item(&head, value)?,
        }
    }
    Ok(())
}

/// A scenario argument: a `Scenario`, an embedded name or a TOML file path (like
/// `--scenario`), or None for the embedded corridor.
pub fn scenario_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Arc<Scenario>> {
    scenario_arg_or(obj, Scenario::corridor)
}

/// [`scenario_arg`] with another scenario for `None`.
pub fn scenario_arg_or(
    obj: Option<&Bound<'_, PyAny>>,
    default: fn() -> Scenario,
) -> PyResult<Arc<Scenario>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Arc::new(default()));
    };
    if let Ok(s) = obj.cast::<PyScenario>() {
        return Ok(s.get().scenario.clone());
    }
    let path: PathBuf = obj.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(
            "scenario: give a tomslam.Scenario, an embedded scenario name, a TOML file path or None",
        )
    })?;
    let source = ScenarioSource::of(&path);
    let scenario = source
        .load()
        .map_err(|e| Failure::from(e).context(&format!("scenario {source}")))?;
    Ok(Arc::new(scenario))
}

#[pymethods]
impl PyScenario {
    /// The embedded scenario `name` (see `Scenario.embedded_names()`); `corridor` is the
    /// paper's corridor.
    #[staticmethod]
    fn embedded(name: &str) -> PyResult<Self> {
        Ok(Self::load(ScenarioSource::Embedded(name))?)
    }

    /// The names of the embedded scenarios.
    #[staticmethod]
    fn embedded_names() -> Vec<&'static str> {
        EMBEDDED.iter().map(|(n, _)| *n).collect()
    }

    /// Parses and validates a scenario from TOML text (the format of `tomslam scenario show`).
    #[staticmethod]
    fn from_toml(text: &str) -> PyResult<Self> {
        Ok(Self::parse_toml(text)?)
    }

    /// Reads, parses and validates a scenario TOML file.
    #[staticmethod]
    fn from_file(path: PathBuf) -> PyResult<Self> {
        Ok(Self::load(ScenarioSource::File(&path))?)
    }

    /// Validates a scenario from a dict with the TOML file's tables and fields (as
    /// `to_dict()` returns); omitted fields take the corridor's values, unknown ones are
    /// errors naming their path.
    #[staticmethod]
    fn from_dict(d: &Bound<'_, PyAny>) -> PyResult<Self> {
        Ok(Self::from_config(config_from_object(d)?)?)
    }

    /// The scenario as TOML text, which `from_toml` reads back to an equal scenario.
    fn to_toml(&self) -> PyResult<String> {
        Ok(self.config.to_toml_string().map_err(Failure::from)?)
    }

    /// The scenario as a dict of its TOML tables (every field, defaults filled in).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.config_dict(py)
    }

    /// A new, validated scenario with `changes` applied: nested dicts merge into the tables
    /// (`{"sensor": {"fov_deg": 170}}`), other values replace (a list of actions replaces
    /// the list), and dotted keys name nested fields (`{"sensor.fov_deg": 170}`). Raises
    /// `ScenarioError` naming the field if the result is invalid.
    fn with_changes(&self, changes: &Bound<'_, PyDict>) -> PyResult<Self> {
        let base = self.config_dict(changes.py())?;
        merge(&base, changes)?;
        Ok(Self::from_config(config_from_object(base.as_any())?)?)
    }

    /// The scenario's name.
    #[getter]
    fn name(&self) -> &str {
        &self.scenario.name
    }

    /// The action names, in order (the names controller scripts use).
    #[getter]
    fn action_names(&self) -> Vec<String> {
        self.scenario
            .actions
            .iter()
            .map(|a| a.name.clone())
            .collect()
    }

    /// The error-bound limit delta.
    #[getter]
    fn delta(&self) -> f64 {
        self.scenario.task.delta
    }

    /// The path length d0 from the start to the destination (m).
    #[getter]
    fn d0_m(&self) -> f64 {
        self.scenario.d0_m()
    }

    /// The number of beacons.
    #[getter]
    fn beacon_count(&self) -> usize {
        self.scenario.world.beacons.len()
    }

    fn __repr__(&self) -> String {
        let s = &self.scenario;
        format!(
            "<tomslam.Scenario {:?}: {} beacons, {} actions, d0 = {} m, delta = {}>",
            s.name,
            s.world.beacons.len(),
            s.actions.len(),
            s.d0_m(),
            s.task.delta
        )
    }

    /// The TOML text.
    fn __str__(&self) -> PyResult<String> {
        self.to_toml()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyScenario>()
            .is_ok_and(|o| o.get().config == self.config)
    }

    /// Pickles as its dict (for multiprocessing and cluster workers).
    fn __reduce__<'py>(
        slf: &Bound<'py, Self>,
    ) -> PyResult<(Bound<'py, PyAny>, (Bound<'py, PyDict>,))> {
        let ctor = slf.get_type().getattr("from_dict")?;
        Ok((ctor, (slf.get().config_dict(slf.py())?,)))
    }
}

/// Adds the class to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyScenario>()
}
