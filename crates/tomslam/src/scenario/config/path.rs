//! `[path]`: the path as a list of points, or a start and a goal to plan it between.

use super::serde_helpers::exact_arrays;
use serde::{Deserialize, Deserializer, Serialize};

/// `[path]`: the planned path; `d` is the distance remaining along it. Either its `points`,
/// or a `start` and a `goal` with a `robot_radius_m` between which the path is planned on the
/// map `world.map` ([`crate::world::plan_path`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(from = "PathFields")]
pub struct PathConfig {
    /// Vertices `[x, y]` (m) from the start to the destination. Default `[[0, 0], [26, 0]]`;
    /// empty (and omitted from the file) when `start` or `goal` is given without them.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub points: Vec<[f64; 2]>,
    /// Start `[x, y]` (m) of a path planned on the map. Default: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub start: Option<[f64; 2]>,
    /// Goal `[x, y]` (m) of a path planned on the map. Default: none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goal: Option<[f64; 2]>,
    /// Radius of the robot (m): a planned path keeps this clearance from the occupied and
    /// unknown cells. Default: none (required with `start` and `goal`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robot_radius_m: Option<f64>,
}

/// `[path]` as written: `points` absent is told apart from `points` given.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PathFields {
    #[serde(default, deserialize_with = "optional_exact_arrays")]
    points: Option<Vec<[f64; 2]>>,
    #[serde(default)]
    start: Option<[f64; 2]>,
    #[serde(default)]
    goal: Option<[f64; 2]>,
    #[serde(default)]
    robot_radius_m: Option<f64>,
}

fn optional_exact_arrays<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Option<Vec<[f64; N]>>, D::Error> {
    exact_arrays(d).map(Some)
}

impl From<PathFields> for PathConfig {
    fn from(f: PathFields) -> Self {
        let planned = f.start.is_some() || f.goal.is_some();
        Self {
            // Without points, a start or goal plans the path; neither keeps the default.
            points: f.points.unwrap_or_else(|| {
                if planned {
                    Vec::new()
                } else {
                    PathConfig::default().points
                }
            }),
            start: f.start,
            goal: f.goal,
            robot_radius_m: f.robot_radius_m,
        }
    }
}

impl Default for PathConfig {
    fn default() -> Self {
        Self {
            points: vec![[0.0, 0.0], [26.0, 0.0]],
            start: None,
            goal: None,
            robot_radius_m: None,
        }
    }
}
