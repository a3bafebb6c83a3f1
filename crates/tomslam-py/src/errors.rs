//! The exception types and the conversion of library errors into them.
//!
//! A [`Failure`] is plain data (it crosses back from a computation run without the
//! interpreter) and becomes a Python exception of its [`Kind`] with the library's message;
//! where the library names a field or a data row, the exception carries it as `.field` or
//! `.row`.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    tomslam,
    TomslamError,
    PyException,
    "Any error raised by tomslam; the message is the library's, naming the field, row or value and what would be valid."
);
create_exception!(
    tomslam,
    ScenarioError,
    TomslamError,
    "A scenario that does not parse or validate. `.field` is the dotted field path (for example `sensor.fov_deg` or `actions[2].speed_m_per_s`) when the library names one, else None."
);
create_exception!(
    tomslam,
    ControllerError,
    TomslamError,
    "A controller spec that does not parse or does not fit the scenario (unknown action, law for another problem, ...)."
);
create_exception!(
    tomslam,
    ModelError,
    TomslamError,
    "An error-growth model that does not parse or validate, or a fit that fails. `.row` is the 1-based data row when the library names one, else None."
);
create_exception!(
    tomslam,
    SolveError,
    TomslamError,
    "A dynamic-programming problem or grid the solver cannot accept (p0 > delta, a grid too large, ...)."
);
create_exception!(
    tomslam,
    PlanError,
    TomslamError,
    "A planner option the covariance planner cannot accept, or a planner failure."
);
create_exception!(
    tomslam,
    MissionError,
    TomslamError,
    "A closed-loop run that failed (for example the filter diverged)."
);

/// Which exception a failure raises.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `TomslamError` itself.
    Other,
    /// `ScenarioError`.
    Scenario,
    /// `ControllerError`.
    Controller,
    /// `ModelError`.
    Model,
    /// `SolveError`.
    Solve,
    /// `PlanError`.
    Plan,
    /// `MissionError`.
    Mission,
}

/// An error on its way to Python: kind, message and the field or row it names.
#[derive(Clone, Debug)]
pub struct Failure {
    /// The exception type.
    pub kind: Kind,
    /// The message.
    pub message: String,
    /// The dotted field path the message names, if any.
    pub field: Option<String>,
    /// The 1-based data row the message names, if any.
    pub row: Option<usize>,
}

impl Failure {
    /// A failure of `kind` with a message.
    pub fn new(kind: Kind, message: impl Into<String>) -> Self {
        Self {
            kind,
            message: message.into(),
            field: None,
            row: None,
        }
    }

    /// A plain `TomslamError`.
    pub fn other(message: impl Into<String>) -> Self {
        Self::new(Kind::Other, message)
    }

    /// The same failure, naming a field.
    pub fn with_field(mut self, field: impl Into<String>) -> Self {
        self.field = Some(field.into());
        self
    }

    /// The value of a keyword argument that takes one of a few names: the named option, or a
    /// failure of `kind` naming the `field` and listing the names.
    pub fn choice<T: Copy>(
        kind: Kind,
        field: &str,
        value: &str,
        options: &[(&str, T)],
    ) -> Result<T, Failure> {
        options
            .iter()
            .find(|(name, _)| *name == value)
            .map(|(_, v)| *v)
            .ok_or_else(|| {
                let names: Vec<String> = options.iter().map(|(n, _)| format!("\"{n}\"")).collect();
                Failure::new(
                    kind,
                    format!("{field} `{value}`: give {}", names.join(" or ")),
                )
                .with_field(field)
            })
    }

    /// The same failure, with `more` after the message.
    pub fn append(mut self, more: &str) -> Self {
        self.message.push_str(more);
        self
    }

    /// The same failure, with context in front of the message.
    pub fn context(mut self, what: &str) -> Self {
        self.message = format!("{what}: {}", self.message);
        self
    }
}

impl From<Failure> for PyErr {
    fn from(f: Failure) -> PyErr {
        let err = match f.kind {
            Kind::Other => TomslamError::new_err(f.message),
            Kind::Scenario => ScenarioError::new_err(f.message),
            Kind::Controller => ControllerError::new_err(f.message),
            Kind::Model => ModelError::new_err(f.message),
            Kind::Solve => SolveError::new_err(f.message),
            Kind::Plan => PlanError::new_err(f.message),
            Kind::Mission => MissionError::new_err(f.message),
        };
        Python::attach(|py| {
            let value = err.value(py);
            // Setting an attribute on a fresh exception instance does not fail; if it ever
            // did, the exception without the attribute is still the right one to raise.
            let _ = value.setattr("field", f.field);
            let _ = value.setattr("row", f.row);
        });
        err
    }
}

impl From<tomslam::scenario::ScenarioError> for Failure {
    fn from(e: tomslam::scenario::ScenarioError) -> Self {
        let field = match &e {
            tomslam::scenario::ScenarioError::Invalid { field, .. } => Some(field.clone()),
            _ => None,
        };
        Failure {
            field,
            ..Failure::new(Kind::Scenario, e.to_string())
        }
    }
}

impl From<tomslam::controllers::SpecError> for Failure {
    fn from(e: tomslam::controllers::SpecError) -> Self {
        use tomslam::controllers::SpecError;
        let message = match e {
            SpecError::LawMismatch { path, error } => format!(
                "control law {path} does not fit the scenario (force=True uses it anyway): {error}"
            ),
            other => other.to_string(),
        };
        Failure::new(Kind::Controller, message)
    }
}

impl From<tomslam::request::InvalidOption> for Failure {
    fn from(e: tomslam::request::InvalidOption) -> Self {
        Failure::other(e.render(e.field, " = ")).with_field(e.field)
    }
}

impl From<tomslam::model::ModelError> for Failure {
    fn from(e: tomslam::model::ModelError) -> Self {
        use tomslam::model::ModelError as M;
        let field = match &e {
            M::BadValue { field, .. } => Some((*field).to_owned()),
            M::File { error, .. } => match error.as_ref() {
                M::BadValue { field, .. } => Some((*field).to_owned()),
                _ => None,
            },
            _ => None,
        };
        Failure {
            field,
            ..Failure::new(Kind::Model, e.to_string())
        }
    }
}

impl From<tomslam::model::fit::FitError> for Failure {
    fn from(e: tomslam::model::fit::FitError) -> Self {
        use tomslam::model::fit::FitError as F;
        let (row, field) = match &e {
            F::BadRow { row, field, .. } => (Some(*row), Some((*field).to_owned())),
            F::UnknownAction { row, .. } => (Some(*row), Some("action".to_owned())),
            F::BadCsv { row, .. } => (Some(*row), None),
            _ => (None, None),
        };
        Failure {
            row,
            field,
            ..Failure::new(Kind::Model, e.to_string())
        }
    }
}

impl From<tomslam::dp::DpError> for Failure {
    fn from(e: tomslam::dp::DpError) -> Self {
        Failure::new(Kind::Solve, e.to_string())
    }
}

impl From<tomslam::plan::PlanError> for Failure {
    fn from(e: tomslam::plan::PlanError) -> Self {
        let field = match &e {
            tomslam::plan::PlanError::InvalidOption { field, .. } => Some(field.clone()),
            tomslam::plan::PlanError::Filter(_) => None,
        };
        Failure {
            field,
            ..Failure::new(Kind::Plan, e.to_string())
        }
    }
}

impl From<tomslam::mission::MissionError> for Failure {
    fn from(e: tomslam::mission::MissionError) -> Self {
        Failure::new(Kind::Mission, e.to_string())
    }
}

impl From<tomslam::collect::CollectError> for Failure {
    fn from(e: tomslam::collect::CollectError) -> Self {
        Failure::new(Kind::Mission, e.to_string())
    }
}

impl From<tomslam::pipeline::ReproduceError> for Failure {
    fn from(e: tomslam::pipeline::ReproduceError) -> Self {
        Failure::other(format!("reproduction failed: {e}"))
    }
}

impl From<tomslam::report::ReportError> for Failure {
    fn from(e: tomslam::report::ReportError) -> Self {
        Failure::other(e.to_string())
    }
}

impl From<csv::Error> for Failure {
    fn from(e: csv::Error) -> Self {
        Failure::other(format!("formatting CSV: {e}"))
    }
}

/// Adds the exception types to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("TomslamError", py.get_type::<TomslamError>())?;
    m.add("ScenarioError", py.get_type::<ScenarioError>())?;
    m.add("ControllerError", py.get_type::<ControllerError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("SolveError", py.get_type::<SolveError>())?;
    m.add("PlanError", py.get_type::<PlanError>())?;
    m.add("MissionError", py.get_type::<MissionError>())?;
    Ok(())
}

impl From<tomslam::report::plot::PlotError> for Failure {
    fn from(e: tomslam::report::plot::PlotError) -> Self {
        Failure::other(e.to_string())
    }
}
