//! Maps shipped inside the library, and the files of an embedded scenario.
//!
//! An embedded scenario runs with no file on disk: its `world.map` names an embedded map as
//! `"embedded:NAME"` ([`EMBEDDED_MAP_PREFIX`]), which validation reads from
//! [`EMBEDDED_MAPS`] instead of a file, wherever the scenario's text is (embedded, printed by
//! `tomslam scenario show` into a file, or given as text). Any other `world.map` is a file.
//! [`export_files`] gives the scenario as files a user can edit and run: its TOML with
//! `world.map` naming the map's YAML file beside it, the YAML and the image, the same bytes
//! as the embedded ones.

use super::{EMBEDDED, ScenarioConfig, ScenarioError};
use crate::world::{MapError, OccupancyGrid};
use std::path::{Path, PathBuf};

/// The prefix of a `world.map` that names an embedded map: `"embedded:office"`.
pub const EMBEDDED_MAP_PREFIX: &str = "embedded:";

/// A map shipped inside the library: its YAML file and the image it names.
#[derive(Clone, Copy, Debug)]
pub struct EmbeddedMap {
    /// The name `world.map = "embedded:NAME"` gives.
    pub name: &'static str,
    /// The YAML file's name (written by [`export_files`]).
    pub yaml_file: &'static str,
    /// The YAML file's text.
    pub yaml: &'static str,
    /// The image's file name, as the YAML's `image` names it.
    pub image_file: &'static str,
    /// The image's bytes.
    pub image: &'static [u8],
}

impl EmbeddedMap {
    /// The occupancy grid.
    ///
    /// # Errors
    /// [`MapError`] (never for the maps of [`EMBEDDED_MAPS`], which a test loads).
    pub fn grid(&self) -> Result<OccupancyGrid, MapError> {
        OccupancyGrid::from_bytes(
            self.yaml,
            self.image,
            &format!("{EMBEDDED_MAP_PREFIX}{}", self.name),
        )
    }
}

/// The embedded maps: `office`, the floor of the embedded `office` scenario (made by
/// `cargo run -p tomslam --example office_map`).
pub const EMBEDDED_MAPS: &[EmbeddedMap] = &[EmbeddedMap {
    name: "office",
    yaml_file: "office.yaml",
    yaml: include_str!("../../scenarios/maps/office.yaml"),
    image_file: "office.pgm",
    image: include_bytes!("../../scenarios/maps/office.pgm"),
}];

/// The embedded map a `world.map` names (`"embedded:NAME"`), as its name; `None` for a file.
pub fn embedded_map_name(map: &Path) -> Option<&str> {
    map.to_str()?.strip_prefix(EMBEDDED_MAP_PREFIX)
}

/// The embedded map `name`, if there is one.
pub fn embedded_map(name: &str) -> Option<&'static EmbeddedMap> {
    EMBEDDED_MAPS.iter().find(|m| m.name == name)
}

/// The grid `world.map` names: an embedded map, or a file read by [`OccupancyGrid::load`].
pub(super) fn load_map(map: &Path) -> Result<OccupancyGrid, ScenarioError> {
    let invalid = |reason: String| ScenarioError::Invalid {
        field: "world.map".to_owned(),
        value: format!("{:?}", map.display().to_string()),
        reason,
    };
    match embedded_map_name(map) {
        Some(name) => {
            let known = EMBEDDED_MAPS
                .iter()
                .map(|m| m.name)
                .collect::<Vec<_>>()
                .join(", ");
            let m = embedded_map(name).ok_or_else(|| {
                invalid(format!(
                    "no embedded map `{name}` (embedded: {known}); give the YAML file of a map, e.g. ./{name}.yaml"
                ))
            })?;
            m.grid().map_err(|e| invalid(e.to_string()))
        }
        None => OccupancyGrid::load(map).map_err(|e| invalid(e.to_string())),
    }
}

/// The files of the embedded scenario `name`, to run it from disk: `NAME.toml` (the embedded
/// text, with an embedded `world.map` replaced by the map's YAML file name) and, for a
/// scenario on an embedded map, the map's YAML file and image beside it. Paths are relative to
/// the folder they go in.
///
/// # Errors
/// [`ScenarioError::UnknownEmbedded`] for an unknown name; [`ScenarioError::Invalid`] naming
/// `world.map` for an embedded map that does not exist.
pub fn export_files(name: &str) -> Result<Vec<(PathBuf, Vec<u8>)>, ScenarioError> {
    let Some(text) = super::embedded_toml(name) else {
        return Err(ScenarioError::UnknownEmbedded {
            name: name.to_owned(),
            known: EMBEDDED
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", "),
        });
    };
    let config = ScenarioConfig::from_toml_str(text)?;
    let mut files = Vec::new();
    let mut toml = text.to_owned();
    if let Some(map) = config.world.map.as_deref()
        && let Some(map_name) = embedded_map_name(map)
    {
        let m = embedded_map(map_name).ok_or_else(|| ScenarioError::Invalid {
            field: "world.map".to_owned(),
            value: format!("{:?}", map.display().to_string()),
            reason: format!("no embedded map `{map_name}`"),
        })?;
        let quoted = format!("\"{EMBEDDED_MAP_PREFIX}{map_name}\"");
        toml = toml.replace(&quoted, &format!("\"{}\"", m.yaml_file));
        files.push((PathBuf::from(m.yaml_file), m.yaml.as_bytes().to_vec()));
        files.push((PathBuf::from(m.image_file), m.image.to_vec()));
    }
    files.insert(
        0,
        (PathBuf::from(format!("{name}.toml")), toml.into_bytes()),
    );
    Ok(files)
}
