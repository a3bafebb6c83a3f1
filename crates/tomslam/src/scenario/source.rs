//! Where a scenario comes from: one rule for every front end.
//!
//! A scenario argument is either the name of an embedded scenario ([`super::EMBEDDED`]) or
//! the path of a TOML file. A bare name — no folder separator and no dot, such as `paper` —
//! is an embedded name (and an unknown one is an error listing the names there are, never a
//! file looked up instead); anything else (`./paper`, `my.toml`, `runs/x.toml`) is a file.
//! So the same text means the same scenario whatever folder it is given in, and an embedded
//! name never reads a file.

use super::{EMBEDDED, Scenario, ScenarioConfig, ScenarioError};
use std::path::Path;

/// A scenario argument, resolved by the rule of the module docs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScenarioSource<'a> {
    /// An embedded scenario's name (possibly unknown; loading says so).
    Embedded(&'a str),
    /// A TOML file.
    File(&'a Path),
}

impl<'a> ScenarioSource<'a> {
    /// The source `arg` names: a bare name (no `/`, `\` or `.`) is embedded, anything else a
    /// file.
    pub fn of(arg: &'a Path) -> Self {
        match arg.to_str() {
            Some(s) if !s.contains(['/', '\\', '.']) => Self::Embedded(s),
            _ => Self::File(arg),
        }
    }

    /// The file this source reads, if any (an input of the command, which its outputs may
    /// not replace).
    pub fn input_file(&self) -> Option<&'a Path> {
        match self {
            Self::Embedded(_) => None,
            Self::File(p) => Some(p),
        }
    }

    /// The parsed, not yet validated, configuration.
    ///
    /// # Errors
    /// [`ScenarioError::UnknownEmbedded`] for an unknown name; [`ScenarioError::Io`] or
    /// [`ScenarioError::Parse`] for a file that cannot be read (its size is bounded by
    /// [`crate::input::MAX_DOCUMENT_BYTES`]) or parsed.
    pub fn load_config(&self) -> Result<ScenarioConfig, ScenarioError> {
        match self {
            Self::Embedded(name) => ScenarioConfig::embedded(name).unwrap_or_else(|| {
                Err(ScenarioError::UnknownEmbedded {
                    name: (*name).to_owned(),
                    known: EMBEDDED
                        .iter()
                        .map(|(n, _)| *n)
                        .collect::<Vec<_>>()
                        .join(", "),
                })
            }),
            Self::File(path) => ScenarioConfig::from_file(path),
        }
    }

    /// The validated scenario.
    ///
    /// # Errors
    /// Those of [`Self::load_config`] and of [`ScenarioConfig::validate`].
    pub fn load(&self) -> Result<Scenario, ScenarioError> {
        self.load_config()?.validate()
    }
}

impl std::fmt::Display for ScenarioSource<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Embedded(name) => f.write_str(name),
            Self::File(path) => write!(f, "{}", path.display()),
        }
    }
}

impl Scenario {
    /// The embedded scenario `name` (see [`EMBEDDED`]).
    ///
    /// # Errors
    /// [`ScenarioError::UnknownEmbedded`], listing the names there are.
    pub fn embedded(name: &str) -> Result<Self, ScenarioError> {
        ScenarioSource::Embedded(name).load()
    }
}
