//! `[world]`: the walls, the beacons and the occupancy-grid map.

use super::serde_helpers::exact_arrays;
use crate::world::World;
use serde::{Deserialize, Serialize};

/// `[world]`: walls and beacons.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WorldConfig {
    /// Walls as segments `[x1, y1, x2, y2]` (m). Default: the corridor's two walls at
    /// y = ±1.5 m from x = −3 m to x = 29 m.
    #[serde(deserialize_with = "exact_arrays")]
    pub walls: Vec<[f64; 4]>,
    /// Point beacons `[x, y]` (m). Default: 21 beacons 1.5 m apart from x = −2 m to x = 28 m,
    /// alternately at y = +1.2 m and y = −1.2 m.
    #[serde(deserialize_with = "exact_arrays")]
    pub beacons: Vec<[f64; 2]>,
    /// An occupancy-grid map: the YAML file of a ROS `map_server` map (see
    /// [`crate::world::occupancy`]), relative to the scenario file's folder (to the current
    /// folder for a scenario given as text), or `"embedded:NAME"` for a map shipped in the
    /// library ([`super::EMBEDDED_MAPS`]). Its occupied and unknown cells block the laser's
    /// line of sight as walls do, and a path may be planned on it (`path.start`, `path.goal`).
    /// Default: none.
    ///
    /// [`super::EMBEDDED_MAPS`]: crate::scenario::EMBEDDED_MAPS
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<std::path::PathBuf>,
}

impl Default for WorldConfig {
    fn default() -> Self {
        let world = World::corridor();
        Self {
            walls: world
                .walls
                .iter()
                .map(|s| [s.a.x, s.a.y, s.b.x, s.b.y])
                .collect(),
            beacons: world.beacons.iter().map(|b| [b.x, b.y]).collect(),
            map: None,
        }
    }
}
