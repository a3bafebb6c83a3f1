//! The whole scenario file: its tables, its default (the embedded corridor) and its reading
//! and writing as TOML.

use super::{
    ActionConfig, CollectConfig, FilterConfig, FitConfig, MissionConfig, PathConfig, RobotConfig,
    SensorConfig, WorldConfig,
};
use crate::scenario::ScenarioError;
use serde::{Deserialize, Serialize};

/// A whole scenario file, as parsed (unchecked). See [`super::CORRIDOR_TOML`] for a commented example.
///
/// [`super::CORRIDOR_TOML`]: crate::scenario::CORRIDOR_TOML
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ScenarioConfig {
    /// Name shown in reports. Default `"corridor"`.
    pub name: String,
    /// Walls and beacons.
    pub world: WorldConfig,
    /// The path from the start to the destination.
    pub path: PathConfig,
    /// Robot kinematics and process noise.
    pub robot: RobotConfig,
    /// The range-bearing sensor.
    pub sensor: SensorConfig,
    /// The action set `U` (eq. 19). Default: the paper's nine actions.
    pub actions: Vec<ActionConfig>,
    /// The error bound, its limit and the time limit.
    pub mission: MissionConfig,
    /// The data-collection protocol of `tomslam collect` (see [`crate::collect`]).
    pub collect: CollectConfig,
    /// The filter variant (see [`crate::ekf`]).
    pub filter: FilterConfig,
    /// How `tomslam reproduce` fits the error models (see [`crate::model::fit`]).
    pub fit: FitConfig,
}

impl Default for ScenarioConfig {
    fn default() -> Self {
        Self {
            name: "corridor".to_owned(),
            world: WorldConfig::default(),
            path: PathConfig::default(),
            robot: RobotConfig::default(),
            sensor: SensorConfig::default(),
            actions: crate::action::paper_actions()
                .iter()
                .map(ActionConfig::from_action)
                .collect(),
            mission: MissionConfig::default(),
            collect: CollectConfig::default(),
            filter: FilterConfig::default(),
            fit: FitConfig::default(),
        }
    }
}

impl ScenarioConfig {
    /// Parses a TOML document; omitted fields take the corridor's values.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        toml::from_str(text).map_err(|e| ScenarioError::Parse(e.to_string().trim().to_owned()))
    }

    /// The config of an embedded scenario by name (see [`super::EMBEDDED`]), or `None`.
    ///
    /// [`super::EMBEDDED`]: crate::scenario::EMBEDDED
    pub fn embedded(name: &str) -> Option<Result<Self, ScenarioError>> {
        crate::scenario::EMBEDDED
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, text)| Self::from_toml_str(text))
    }

    /// Reads and parses (without validating) a scenario file. A relative `world.map` is taken
    /// relative to the file's folder (an embedded map, `"embedded:NAME"`, is not a file).
    pub fn from_file(path: &std::path::Path) -> Result<Self, ScenarioError> {
        let text = crate::input::read_text_bounded(path, crate::input::MAX_DOCUMENT_BYTES)
            .map_err(|e| ScenarioError::Io {
                path: path.display().to_string(),
                message: e.to_string(),
            })?;
        let mut config = Self::from_toml_str(&text)?;
        if let (Some(map), Some(dir)) = (&config.world.map, path.parent())
            && map.is_relative()
            && crate::scenario::embedded_map_name(map).is_none()
        {
            config.world.map = Some(dir.join(map));
        }
        Ok(config)
    }

    /// The config as TOML.
    pub fn to_toml_string(&self) -> Result<String, ScenarioError> {
        toml::to_string(self).map_err(|e| ScenarioError::Parse(e.to_string()))
    }
}
