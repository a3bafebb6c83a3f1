//! Reading and writing models: JSON, presets and model files.

use super::action_set::Model;
use super::error::ModelError;
use super::paper::paper_model;

impl Model {
    /// Parses and validates a JSON model (format in the module docs).
    pub fn from_json(text: &str) -> Result<Model, ModelError> {
        let m: Model = serde_json::from_str(text)?;
        m.validate()?;
        Ok(m)
    }

    /// Pretty JSON in the documented format.
    pub fn to_json(&self) -> String {
        // Serialising plain data with string keys cannot fail.
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// A built-in model by name (`paper`).
    pub fn preset(name: &str) -> Result<Model, ModelError> {
        match name {
            "paper" => Ok(paper_model()),
            other => Err(ModelError::UnknownPreset(other.to_owned())),
        }
    }

    /// The model a model argument names: the preset `paper`, or else a JSON file (read with
    /// the bound [`crate::input::MAX_DOCUMENT_BYTES`]).
    ///
    /// # Errors
    /// [`ModelError::Read`] for a file that cannot be read, [`ModelError::File`] for one
    /// that does not hold a valid model.
    pub fn load(arg: &std::path::Path) -> Result<Model, ModelError> {
        if arg.to_str() == Some("paper") {
            return Ok(paper_model());
        }
        Self::from_file(arg)
    }

    /// The model of a JSON file (read with the bound [`crate::input::MAX_DOCUMENT_BYTES`]).
    ///
    /// # Errors
    /// As [`Self::load`].
    pub fn from_file(path: &std::path::Path) -> Result<Model, ModelError> {
        let text = crate::input::read_text_bounded(path, crate::input::MAX_DOCUMENT_BYTES)?;
        Model::from_json(&text).map_err(|e| ModelError::File {
            path: path.display().to_string(),
            error: Box::new(e),
        })
    }
}
