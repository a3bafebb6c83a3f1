//! Errors in a model (`ModelError`).

use thiserror::Error;

/// Errors in a model.
#[derive(Debug, Error)]
pub enum ModelError {
    /// The action set is empty.
    #[error("the model has no actions; give at least one action")]
    EmptyActionSet,
    /// A numeric field is out of range.
    #[error("action `{action}`: {field} = {value} {reason}")]
    BadValue {
        /// Action name.
        action: String,
        /// Field name.
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What is required.
        reason: &'static str,
    },
    /// A tabulated map is malformed.
    #[error("action `{action}`: tabulated p_map {reason}")]
    BadTable {
        /// Action name.
        action: String,
        /// What is wrong.
        reason: String,
    },
    /// Two actions share a name.
    #[error("action name `{0}` appears twice; names must be unique")]
    DuplicateName(String),
    /// An action name is empty.
    #[error("action {index} has an empty name")]
    EmptyName {
        /// Position in the action list.
        index: usize,
    },
    /// More actions than the solver can index.
    #[error("the model has {0} actions; at most 250 are supported")]
    TooManyActions(usize),
    /// The JSON could not be parsed.
    #[error("model JSON: {0}")]
    Json(#[from] serde_json::Error),
    /// Unknown preset name.
    #[error("unknown model preset `{0}`; known presets: paper")]
    UnknownPreset(String),
    /// A model file cannot be read.
    #[error("reading model file: {0}")]
    Read(#[from] crate::input::InputError),
    /// A model file does not hold a valid model.
    #[error("model file {path}: {error}")]
    File {
        /// The file.
        path: String,
        /// What is wrong with its model.
        error: Box<ModelError>,
    },
}
