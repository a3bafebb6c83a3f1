//! Scenario files: the world, the path, the robot, the sensor, the action set and the mission
//! (Sections II-C and IV of the paper).
//!
//! A scenario is written in TOML. It is parsed into [`ScenarioConfig`] (every table rejects
//! unknown fields, every field has a documented unit and default), then validated once by
//! [`ScenarioConfig::validate`] into a checked [`Scenario`] that the simulator, the filter and
//! the closed loop accept without further checks. Omitted fields take the values of the
//! embedded corridor scenario ([`CORRIDOR_TOML`]), which reproduces the paper's example:
//! a straight corridor, 21 beacons, a destination 26 m from the start, a 20 m / 180° laser
//! scanning every 0.3 s, and the nine actions of eq. (19).

mod config;
pub mod edit;
mod embedded;
pub mod fields;
mod legs;
mod source;
mod validate;

pub use config::{
    ActionConfig, ActionKind, AssociationConfig, Backend, CollectConfig, DistanceSource,
    FilterConfig, FitConfig, Jacobians, MissionConfig, PathConfig, RobotConfig, ScenarioConfig,
    SensorConfig, WorldConfig,
};
pub use embedded::{
    EMBEDDED_MAP_PREFIX, EMBEDDED_MAPS, EmbeddedMap, embedded_map, embedded_map_name, export_files,
};
pub use legs::{Leg, MAX_WAYPOINTS, WAYPOINT_TOLERANCE_M};
pub use source::ScenarioSource;

use crate::action::Action;
use crate::geometry::Polyline;
use crate::metric::ErrorMetric;
use crate::world::{Association, MotionNoise, SensorParams, World};
use serde::Serialize;
use std::path::Path;

/// The embedded default scenario: the paper's corridor, as an editable, commented TOML file
/// (printed by `tomslam scenario show`).
pub const CORRIDOR_TOML: &str = include_str!("../../scenarios/corridor.toml");

/// The embedded `paper` scenario: the corridor without fins, calibrated by
/// [`crate::study::calibrate`] towards the paper's published error models (Section IV-A; its
/// fitted increments are within 20–38 % of them), where driving all the way forward at any
/// speed passes `δ` and turning back is necessary.
pub const PAPER_TOML: &str = include_str!("../../scenarios/paper.toml");

/// The embedded `office` scenario: an office floor 30 m × 20 m with rooms, doors and a
/// corridor loop, on the embedded occupancy-grid map `office` ([`EMBEDDED_MAPS`]), with a
/// path planned from a start through two waypoints to a goal.
pub const OFFICE_TOML: &str = include_str!("../../scenarios/office.toml");

/// The embedded scenarios by name, each an editable, commented TOML file: `--scenario NAME`
/// and `tomslam scenario show NAME` take these names.
pub const EMBEDDED: &[(&str, &str)] = &[
    ("paper", PAPER_TOML),
    ("corridor", CORRIDOR_TOML),
    ("office", OFFICE_TOML),
];

/// The TOML text of the embedded scenario `name`, if there is one.
pub fn embedded_toml(name: &str) -> Option<&'static str> {
    EMBEDDED.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Largest number of integration steps (`mission.time_limit_s / robot.dt_s`) a scenario may
/// ask for: 1e7 steps (a 1e6 s mission at the default 0.1 s) take about half a minute.
pub const MAX_INTEGRATION_STEPS: u64 = 10_000_000;
/// Largest path length and sensor range (m).
pub const MAX_PATH_LENGTH_M: f64 = 100_000.0;
/// Largest number of beacons: the filter's state holds three numbers for the robot and two
/// per mapped beacon, and its update costs the square of that (500 beacons: a state of 1003).
pub const MAX_BEACONS: usize = 500;
/// Largest number of actions in the action set `U` (each one a column of every DP node).
pub const MAX_ACTIONS: usize = 64;
/// Largest number of walls (each one tested by every laser return).
pub const MAX_WALLS: usize = 10_000;
/// Largest number of path points.
pub const MAX_PATH_POINTS: usize = 10_000;
/// Largest number of transitions a scenario's collection protocol may log (10⁷, about 1 GB
/// of rows in memory).
pub const MAX_COLLECT_TRANSITIONS: usize = 10_000_000;
/// Largest bound `δ` on `p` (the range `fit` accepts for `p`).
pub const MAX_DELTA: f64 = 1.0e6;
pub use crate::action::MAX_SPEED_M_PER_S;

/// An error reading or validating a scenario.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario file {path}: {message}")]
    Io {
        /// The path given.
        path: String,
        /// The operating system's message.
        message: String,
    },
    /// The TOML is malformed, has a wrong type or an unknown field.
    #[error("invalid scenario TOML: {0}")]
    Parse(String),
    /// No embedded scenario has this name (a bare name given as a scenario argument is one,
    /// see [`ScenarioSource`]).
    #[error(
        "no embedded scenario `{name}` (embedded: {known}); give a TOML file path, e.g. ./{name}.toml"
    )]
    UnknownEmbedded {
        /// The name asked for.
        name: String,
        /// The names there are, comma-separated.
        known: String,
    },
    /// A field has a value the algorithms cannot accept.
    #[error("scenario field `{field}` = {value}: {reason}")]
    Invalid {
        /// Dotted path of the field, e.g. `sensor.period_s` or `actions[2].speed_m_per_s`.
        field: String,
        /// The offending value, as written.
        value: String,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// The field table [`fields::FIELDS`] does not describe a field as validation reads it
    /// (a defect of the library, never of the scenario file).
    #[error("scenario field `{field}` {reason} in the library's field table")]
    FieldTable {
        /// Dotted path of the field.
        field: String,
        /// How the table disagrees.
        reason: String,
    },
}

/// The robot part of a checked scenario.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Robot {
    /// Prediction period (s).
    pub dt_s: f64,
    /// True process noise (the filter uses the same unless a test scales it).
    pub noise: MotionNoise,
    /// Path-following controller used during forward and backward actions.
    pub steering: Steering,
}

/// Path following during forward and backward actions (Section II-B: the path is planned,
/// the controller chooses only direction and speed along it). The robot steers on its
/// *estimated* pose towards the path: desired heading = path direction − atan(offset /
/// lookahead), turn rate = gain × heading error, clamped.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Steering {
    /// Gain on the heading error (1/s).
    pub gain_per_s: f64,
    /// Lookahead distance for the lateral offset (m).
    pub lookahead_m: f64,
    /// Largest steering turn rate (rad/s).
    pub max_rate_rad_per_s: f64,
}

/// The task of a checked scenario (TOML table `[mission]`): the error bound, its limit `δ`,
/// the time limit and where `d_k` comes from.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Task {
    /// The error-bound metric.
    pub metric: ErrorMetric,
    /// The bound `δ`.
    pub delta: f64,
    /// Simulated-time limit (s).
    pub time_limit_s: f64,
    /// Source of `d_k`.
    pub distance: DistanceSource,
    /// Arc lengths along the path (m) of the mission's waypoints (`[mission] waypoints`),
    /// strictly increasing, each strictly inside the path; empty for a mission of one leg.
    /// See [`Scenario::legs`].
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub waypoints_s_m: Vec<f64>,
}

/// A validated scenario: every number finite and in range, ready for the simulator.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Scenario {
    /// Name shown in reports.
    pub name: String,
    /// Walls and beacons.
    pub world: World,
    /// Path from start to destination, of positive length.
    pub path: Polyline,
    /// Robot kinematics and noise.
    pub robot: Robot,
    /// Sensor model.
    pub sensor: SensorParams,
    /// Data association.
    pub association: Association,
    /// Non-empty action set with unique names, containing at least one forward action.
    pub actions: Vec<Action>,
    /// The task: error bound, `δ`, time limit, source of `d_k`.
    pub task: Task,
    /// Data-collection protocol.
    pub collect: CollectConfig,
    /// The filter variant.
    pub filter: FilterConfig,
    /// How the reproduction fits the error models.
    pub fit: FitConfig,
}

impl Scenario {
    /// The embedded corridor scenario of the paper.
    #[allow(clippy::expect_used)] // a constant of the crate, validated by a unit test
    pub fn corridor() -> Self {
        ScenarioConfig::from_toml_str(CORRIDOR_TOML)
            .and_then(|c| c.validate())
            .expect("the embedded corridor scenario is valid")
    }

    /// The embedded `paper` scenario ([`PAPER_TOML`]).
    #[allow(clippy::expect_used)] // a constant of the crate, validated by a test
    pub fn paper() -> Self {
        ScenarioConfig::from_toml_str(PAPER_TOML)
            .and_then(|c| c.validate())
            .expect("the embedded paper scenario is valid")
    }

    /// Parses and validates a TOML document.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        ScenarioConfig::from_toml_str(text)?.validate()
    }

    /// Reads, parses and validates a scenario file (a relative `world.map` is taken relative
    /// to the file's folder).
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        ScenarioConfig::from_file(path)?.validate()
    }

    /// Length of the path, the initial distance `d_0` (m).
    pub fn d0_m(&self) -> f64 {
        self.path.length()
    }

    /// Index of the action with the given name.
    pub fn action_index(&self, name: &str) -> Option<usize> {
        self.actions.iter().position(|a| a.name == name)
    }
}
