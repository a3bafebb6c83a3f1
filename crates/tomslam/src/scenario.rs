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

use crate::action::{Action, Motion};
use crate::geometry::{Polyline, Segment};
use crate::metric::ErrorMetric;
use crate::world::{Association, MotionNoise, SensorParams, World};
use nalgebra::Point2;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The embedded default scenario: the paper's corridor, as an editable, commented TOML file
/// (printed by `tomslam scenario show`).
pub const CORRIDOR_TOML: &str = include_str!("../scenarios/corridor.toml");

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
}

fn invalid(
    field: impl Into<String>,
    value: impl ToString,
    reason: impl Into<String>,
) -> ScenarioError {
    ScenarioError::Invalid {
        field: field.into(),
        value: value.to_string(),
        reason: reason.into(),
    }
}

/// Checks that `x` is finite and strictly positive.
fn positive(field: &str, x: f64) -> Result<f64, ScenarioError> {
    if !x.is_finite() {
        return Err(invalid(field, x, "must be a finite number"));
    }
    if x <= 0.0 {
        return Err(invalid(field, x, "must be greater than zero"));
    }
    Ok(x)
}

/// Checks that `x` is finite and not negative.
fn non_negative(field: &str, x: f64) -> Result<f64, ScenarioError> {
    if !x.is_finite() {
        return Err(invalid(field, x, "must be a finite number"));
    }
    if x < 0.0 {
        return Err(invalid(field, x, "must not be negative"));
    }
    Ok(x)
}

fn finite_point(field: &str, p: [f64; 2]) -> Result<Point2<f64>, ScenarioError> {
    if !(p[0].is_finite() && p[1].is_finite()) {
        return Err(invalid(
            field,
            format!("{p:?}"),
            "coordinates must be finite numbers",
        ));
    }
    Ok(Point2::new(p[0], p[1]))
}

/// A whole scenario file, as parsed (unchecked). See [`CORRIDOR_TOML`] for a commented example.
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
}

/// `[world]`: walls and beacons.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WorldConfig {
    /// Walls as segments `[x1, y1, x2, y2]` (m). Default: the corridor's two walls at
    /// y = ±1.5 m from x = −3 m to x = 29 m.
    pub walls: Vec<[f64; 4]>,
    /// Point beacons `[x, y]` (m). Default: 21 beacons 1.5 m apart from x = −2 m to x = 28 m,
    /// alternately at y = +1.2 m and y = −1.2 m.
    pub beacons: Vec<[f64; 2]>,
}

/// `[path]`: the planned path; `d` is the distance remaining along it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PathConfig {
    /// Vertices `[x, y]` (m) from the start to the destination. Default `[[0, 0], [26, 0]]`.
    pub points: Vec<[f64; 2]>,
}

/// `[robot]`: unicycle kinematics and process noise on the commanded velocities.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    /// Prediction (and ground-truth integration) period (s). Default 0.1.
    pub dt_s: f64,
    /// Floor of the linear-velocity noise standard deviation (m/s).
    pub sigma_v_floor_m_per_s: f64,
    /// Linear-velocity noise standard deviation per unit speed (dimensionless):
    /// `σ_v = floor + k·|v|`.
    pub sigma_v_per_speed: f64,
    /// Floor of the angular-velocity noise standard deviation (deg/s).
    pub sigma_w_floor_deg_per_s: f64,
    /// Angular-velocity noise standard deviation per unit linear speed (deg/m).
    pub sigma_w_per_speed_deg_per_m: f64,
    /// Angular-velocity noise standard deviation per unit turn rate (dimensionless):
    /// `σ_ω = floor + k_v·|v| + k_ω·|ω|`.
    pub sigma_w_per_rate: f64,
    /// Path following while driving: turn-rate gain on the heading error (1/s). Default 1.0.
    pub steering_gain_per_s: f64,
    /// Path following: the lateral offset is corrected over this distance (m). Default 1.5.
    pub steering_lookahead_m: f64,
    /// Path following: largest steering turn rate (deg/s). Default 10.
    pub max_steering_deg_per_s: f64,
}

/// `[sensor]`: the laser range-bearing sensor observing point beacons.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorConfig {
    /// Maximum range (m). Default 20.
    pub max_range_m: f64,
    /// Field of view, centred on the heading (deg), in (0, 360]. Default 180.
    pub fov_deg: f64,
    /// Time between scans (s); a whole multiple of `robot.dt_s`. Default 0.3.
    pub period_s: f64,
    /// Range noise standard deviation (m).
    pub sigma_range_m: f64,
    /// Bearing noise standard deviation (deg).
    pub sigma_bearing_deg: f64,
    /// Data association: `"known_identity"` (default) or `"nearest_neighbour"`.
    pub association: AssociationConfig,
    /// χ² gate for nearest-neighbour association (2 degrees of freedom). Default 13.8
    /// (99.9 %).
    pub gate_chi2: f64,
}

/// How observations are associated with mapped landmarks.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AssociationConfig {
    /// Each observation carries the beacon's identity.
    KnownIdentity,
    /// Gated nearest neighbour on the Mahalanobis distance.
    NearestNeighbour,
}

/// One `[[actions]]` entry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionConfig {
    /// Short unique name, e.g. `"fwd15"`.
    pub name: String,
    /// `"forward"`, `"backward"` or `"rotate"` (180° in place).
    pub kind: ActionKind,
    /// Speed for forward/backward actions (m/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_m_per_s: Option<f64>,
    /// Duration of forward/backward actions (s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub duration_s: Option<f64>,
    /// Turn rate of a rotation (deg/s); its duration is 180 / rate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rate_deg_per_s: Option<f64>,
}

/// The kind of an action.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActionKind {
    /// Drive towards the destination.
    Forward,
    /// Drive back towards the start.
    Backward,
    /// Rotate 180° in place.
    Rotate,
}

/// `[mission]`: the error bound and the limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MissionConfig {
    /// The error bound `p` (Remark 2.1): `"max_diag_pose_cov"` (default),
    /// `"trace_pose_cov"`, `"max_diag_full_cov"` or `"det_pose_cov"`.
    pub metric: ErrorMetric,
    /// The bound `δ` on `p` (units of the metric; m² for the default). Default 0.015.
    pub delta: f64,
    /// Simulated-time limit (s); reaching it is a failure. Default 6000.
    pub time_limit_s: f64,
    /// Where `d_k` comes from: `"commanded"` (eq. 11, the paper's choice, default) or
    /// `"estimated"` (the filter's pose projected onto the path).
    pub distance: DistanceSource,
}

/// Settings of the collection protocol (scenario table `[collect]`; the protocol is described in [`crate::collect`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CollectConfig {
    /// Noise seeds per (forward, backward) action pair. Default 3.
    pub seeds_per_pair: usize,
    /// Decision steps per run. Default 150.
    pub steps_per_run: usize,
    /// Rotate back once `p > upper_factor·δ`. Default 1.3.
    pub upper_factor: f64,
    /// Rotate forward again once `p < lower_factor·δ`. Default 0.15.
    pub lower_factor: f64,
    /// Boost levels, as fractions of `δ`, one per seed of a pair (cycled): forward legs drive
    /// the fastest forward action until `p` reaches the level. Default `[0.0, 0.4, 0.7]`.
    pub boost_fractions: Vec<f64>,
}

impl Default for CollectConfig {
    fn default() -> Self {
        Self {
            seeds_per_pair: 3,
            steps_per_run: 150,
            upper_factor: 1.3,
            lower_factor: 0.15,
            boost_fractions: vec![0.0, 0.4, 0.7],
        }
    }
}

/// Where the closed loop takes the distance to the destination from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DistanceSource {
    /// Commanded travel, eq. (11).
    #[default]
    Commanded,
    /// The filter's estimated position projected onto the path.
    Estimated,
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
        }
    }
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
        }
    }
}

impl Default for PathConfig {
    fn default() -> Self {
        Self {
            points: vec![[0.0, 0.0], [26.0, 0.0]],
        }
    }
}

impl Default for RobotConfig {
    fn default() -> Self {
        let n = MotionNoise::default();
        Self {
            dt_s: 0.1,
            sigma_v_floor_m_per_s: n.v_floor_m_per_s,
            sigma_v_per_speed: n.v_per_speed,
            sigma_w_floor_deg_per_s: n.w_floor_rad_per_s.to_degrees(),
            sigma_w_per_speed_deg_per_m: n.w_per_speed_rad_per_m.to_degrees(),
            sigma_w_per_rate: n.w_per_rate,
            steering_gain_per_s: 1.0,
            steering_lookahead_m: 1.5,
            max_steering_deg_per_s: 10.0,
        }
    }
}

impl Default for SensorConfig {
    fn default() -> Self {
        let s = SensorParams::default();
        Self {
            max_range_m: s.max_range_m,
            fov_deg: s.fov_rad.to_degrees(),
            period_s: s.period_s,
            sigma_range_m: s.sigma_range_m,
            sigma_bearing_deg: s.sigma_bearing_rad.to_degrees(),
            association: AssociationConfig::KnownIdentity,
            gate_chi2: 13.8,
        }
    }
}

impl Default for MissionConfig {
    fn default() -> Self {
        Self {
            metric: ErrorMetric::MaxDiagPoseCov,
            delta: 0.015,
            time_limit_s: 6000.0,
            distance: DistanceSource::Commanded,
        }
    }
}

impl ActionConfig {
    /// The config entry describing an action.
    pub fn from_action(a: &Action) -> Self {
        match a.motion {
            Motion::Forward { speed_m_per_s } | Motion::Backward { speed_m_per_s } => Self {
                name: a.name.clone(),
                kind: if matches!(a.motion, Motion::Forward { .. }) {
                    ActionKind::Forward
                } else {
                    ActionKind::Backward
                },
                speed_m_per_s: Some(speed_m_per_s),
                duration_s: Some(a.duration_s),
                rate_deg_per_s: None,
            },
            Motion::Rotate { rate_rad_per_s } => Self {
                name: a.name.clone(),
                kind: ActionKind::Rotate,
                speed_m_per_s: None,
                duration_s: None,
                rate_deg_per_s: Some(rate_rad_per_s.to_degrees()),
            },
        }
    }

    fn validate(&self, i: usize) -> Result<Action, ScenarioError> {
        let field = |f: &str| format!("actions[{i}].{f}");
        if self.name.trim().is_empty() {
            return Err(invalid(field("name"), "\"\"", "every action needs a name"));
        }
        match self.kind {
            ActionKind::Forward | ActionKind::Backward => {
                if self.rate_deg_per_s.is_some() {
                    return Err(invalid(
                        field("rate_deg_per_s"),
                        self.rate_deg_per_s.unwrap_or_default(),
                        "only rotations have a turn rate; use speed_m_per_s and duration_s",
                    ));
                }
                let speed = self.speed_m_per_s.ok_or_else(|| {
                    invalid(
                        field("speed_m_per_s"),
                        "missing",
                        "forward/backward actions need a speed",
                    )
                })?;
                let duration = self.duration_s.ok_or_else(|| {
                    invalid(
                        field("duration_s"),
                        "missing",
                        "forward/backward actions need a duration",
                    )
                })?;
                let speed = positive(&field("speed_m_per_s"), speed)?;
                let duration = positive(&field("duration_s"), duration)?;
                Ok(if self.kind == ActionKind::Forward {
                    Action::forward(&self.name, speed, duration)
                } else {
                    Action::backward(&self.name, speed, duration)
                })
            }
            ActionKind::Rotate => {
                if self.speed_m_per_s.is_some() || self.duration_s.is_some() {
                    return Err(invalid(
                        field("kind"),
                        "\"rotate\"",
                        "a rotation takes only rate_deg_per_s (its duration is 180 / rate)",
                    ));
                }
                let rate = self.rate_deg_per_s.ok_or_else(|| {
                    invalid(
                        field("rate_deg_per_s"),
                        "missing",
                        "a rotation needs a turn rate",
                    )
                })?;
                let rate = positive(&field("rate_deg_per_s"), rate)?;
                Ok(Action::rotate(&self.name, rate.to_radians()))
            }
        }
    }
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
}

impl ScenarioConfig {
    /// Parses a TOML document; omitted fields take the corridor's values.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        toml::from_str(text).map_err(|e| ScenarioError::Parse(e.to_string().trim().to_owned()))
    }

    /// The config as TOML.
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("scenario config serialises to TOML")
    }

    /// Validates every field into a checked [`Scenario`].
    pub fn validate(&self) -> Result<Scenario, ScenarioError> {
        // World.
        let mut walls = Vec::with_capacity(self.world.walls.len());
        for (i, w) in self.world.walls.iter().enumerate() {
            let f = format!("world.walls[{i}]");
            let a = finite_point(&f, [w[0], w[1]])?;
            let b = finite_point(&f, [w[2], w[3]])?;
            walls.push(Segment::new(a, b));
        }
        let mut beacons = Vec::with_capacity(self.world.beacons.len());
        for (i, b) in self.world.beacons.iter().enumerate() {
            beacons.push(finite_point(&format!("world.beacons[{i}]"), *b)?);
        }
        if beacons.is_empty() {
            return Err(invalid(
                "world.beacons",
                "[]",
                "SLAM needs at least one beacon",
            ));
        }
        // Path.
        if self.path.points.len() < 2 {
            return Err(invalid(
                "path.points",
                format!("{:?}", self.path.points),
                "a path needs at least two points, start and destination",
            ));
        }
        let mut points = Vec::with_capacity(self.path.points.len());
        for (i, p) in self.path.points.iter().enumerate() {
            points.push(finite_point(&format!("path.points[{i}]"), *p)?);
        }
        let path = Polyline::new(points);
        if path.length() <= 1e-9 {
            return Err(invalid(
                "path.points",
                format!("{:?}", self.path.points),
                "the path has zero length; start and destination must differ",
            ));
        }
        // Robot.
        let r = &self.robot;
        let dt_s = positive("robot.dt_s", r.dt_s)?;
        let noise = MotionNoise {
            v_floor_m_per_s: non_negative("robot.sigma_v_floor_m_per_s", r.sigma_v_floor_m_per_s)?,
            v_per_speed: non_negative("robot.sigma_v_per_speed", r.sigma_v_per_speed)?,
            w_floor_rad_per_s: non_negative(
                "robot.sigma_w_floor_deg_per_s",
                r.sigma_w_floor_deg_per_s,
            )?
            .to_radians(),
            w_per_speed_rad_per_m: non_negative(
                "robot.sigma_w_per_speed_deg_per_m",
                r.sigma_w_per_speed_deg_per_m,
            )?
            .to_radians(),
            w_per_rate: non_negative("robot.sigma_w_per_rate", r.sigma_w_per_rate)?,
        };
        // Sensor.
        let s = &self.sensor;
        let max_range_m = positive("sensor.max_range_m", s.max_range_m)?;
        let fov_deg = positive("sensor.fov_deg", s.fov_deg)?;
        if fov_deg > 360.0 {
            return Err(invalid("sensor.fov_deg", fov_deg, "must be at most 360"));
        }
        let period_s = positive("sensor.period_s", s.period_s)?;
        let ratio = period_s / dt_s;
        if ratio < 1.0 - 1e-9 || (ratio - ratio.round()).abs() > 1e-6 {
            return Err(invalid(
                "sensor.period_s",
                period_s,
                format!("must be a whole multiple of robot.dt_s = {dt_s}"),
            ));
        }
        let sigma_range_m = positive("sensor.sigma_range_m", s.sigma_range_m)?;
        let sigma_bearing_rad =
            positive("sensor.sigma_bearing_deg", s.sigma_bearing_deg)?.to_radians();
        let association = match s.association {
            AssociationConfig::KnownIdentity => Association::KnownIdentity,
            AssociationConfig::NearestNeighbour => Association::NearestNeighbour {
                gate_chi2: positive("sensor.gate_chi2", s.gate_chi2)?,
            },
        };
        let sensor = SensorParams {
            max_range_m,
            fov_rad: fov_deg.to_radians(),
            period_s,
            sigma_range_m,
            sigma_bearing_rad,
        };
        // Actions.
        if self.actions.is_empty() {
            return Err(invalid(
                "actions",
                "[]",
                "the action set U must not be empty",
            ));
        }
        let mut actions = Vec::with_capacity(self.actions.len());
        for (i, a) in self.actions.iter().enumerate() {
            let action = a.validate(i)?;
            if actions.iter().any(|b: &Action| b.name == action.name) {
                return Err(invalid(
                    format!("actions[{i}].name"),
                    format!("{:?}", action.name),
                    "action names must be unique",
                ));
            }
            actions.push(action);
        }
        if !actions
            .iter()
            .any(|a| matches!(a.motion, Motion::Forward { .. }))
        {
            return Err(invalid(
                "actions",
                format!("{} actions", actions.len()),
                "needs at least one forward action, or the destination can never be reached",
            ));
        }
        // Mission.
        let m = &self.mission;
        let task = Task {
            metric: m.metric,
            delta: positive("mission.delta", m.delta)?,
            time_limit_s: positive("mission.time_limit_s", m.time_limit_s)?,
            distance: m.distance,
        };
        if self.name.trim().is_empty() {
            return Err(invalid("name", "\"\"", "give the scenario a name"));
        }
        let c = &self.collect;
        if c.seeds_per_pair == 0 || c.seeds_per_pair > 1000 {
            return Err(invalid(
                "collect.seeds_per_pair",
                c.seeds_per_pair,
                "must be between 1 and 1000",
            ));
        }
        if c.steps_per_run < 2 || c.steps_per_run > 100_000 {
            return Err(invalid(
                "collect.steps_per_run",
                c.steps_per_run,
                "must be between 2 and 100000",
            ));
        }
        for (i, f) in c.boost_fractions.iter().enumerate() {
            if !(f.is_finite() && (0.0..1.0).contains(f)) {
                return Err(invalid(
                    format!("collect.boost_fractions[{i}]"),
                    f,
                    "must be in [0, 1)",
                ));
            }
        }
        let upper = positive("collect.upper_factor", c.upper_factor)?;
        let lower = positive("collect.lower_factor", c.lower_factor)?;
        if lower >= upper {
            return Err(invalid(
                "collect.lower_factor",
                lower,
                format!("must be below collect.upper_factor = {upper}"),
            ));
        }
        let steering = Steering {
            gain_per_s: non_negative("robot.steering_gain_per_s", r.steering_gain_per_s)?,
            lookahead_m: positive("robot.steering_lookahead_m", r.steering_lookahead_m)?,
            max_rate_rad_per_s: non_negative(
                "robot.max_steering_deg_per_s",
                r.max_steering_deg_per_s,
            )?
            .to_radians(),
        };
        Ok(Scenario {
            name: self.name.clone(),
            world: World { walls, beacons },
            path,
            robot: Robot {
                dt_s,
                noise,
                steering,
            },
            sensor,
            association,
            actions,
            task,
            collect: self.collect.clone(),
        })
    }
}

impl Scenario {
    /// The embedded corridor scenario of the paper.
    pub fn corridor() -> Self {
        ScenarioConfig::from_toml_str(CORRIDOR_TOML)
            .and_then(|c| c.validate())
            .expect("the embedded corridor scenario is valid")
    }

    /// Parses and validates a TOML document.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        ScenarioConfig::from_toml_str(text)?.validate()
    }

    /// Reads, parses and validates a scenario file.
    pub fn from_file(path: &Path) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_toml_str(&text)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_corridor_equals_the_defaults() {
        // Omitted fields default to the corridor, so the embedded file and an empty file
        // must describe the same scenario (up to degree/radian round-off).
        let parsed =
            serde_json::to_value(ScenarioConfig::from_toml_str(CORRIDOR_TOML).unwrap()).unwrap();
        let defaults = serde_json::to_value(ScenarioConfig::default()).unwrap();
        assert_close(&parsed, &defaults, "");
        let s = Scenario::corridor();
        assert_eq!(s.world.beacons.len(), 21);
        assert!((s.d0_m() - 26.0).abs() < 1e-12);
        assert_eq!(s.actions, crate::action::paper_actions());
    }

    #[test]
    fn round_trips_through_toml() {
        let c = ScenarioConfig::default();
        let back = ScenarioConfig::from_toml_str(&c.to_toml_string()).unwrap();
        assert_eq!(c, back);
    }

    fn assert_close(a: &serde_json::Value, b: &serde_json::Value, at: &str) {
        use serde_json::Value;
        match (a, b) {
            (Value::Number(x), Value::Number(y)) => {
                let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
                assert!(
                    (x - y).abs() <= 1e-12 * x.abs().max(1.0),
                    "{at}: {x} vs {y}"
                );
            }
            (Value::Array(x), Value::Array(y)) => {
                assert_eq!(x.len(), y.len(), "{at}: lengths differ");
                for (i, (u, v)) in x.iter().zip(y).enumerate() {
                    assert_close(u, v, &format!("{at}[{i}]"));
                }
            }
            (Value::Object(x), Value::Object(y)) => {
                assert_eq!(x.len(), y.len(), "{at}: keys differ");
                for (k, u) in x {
                    assert_close(u, &y[k], &format!("{at}.{k}"));
                }
            }
            _ => assert_eq!(a, b, "{at}"),
        }
    }

    fn err_of(text: &str) -> String {
        Scenario::from_toml_str(text).unwrap_err().to_string()
    }

    #[test]
    fn bad_values_name_their_field() {
        assert!(err_of("[sensor]\nperiod_s = 0.0").contains("sensor.period_s"));
        assert!(err_of("[sensor]\nperiod_s = nan").contains("sensor.period_s"));
        assert!(err_of("[sensor]\nfov_deg = 0.0").contains("sensor.fov_deg"));
        assert!(err_of("[robot]\nsigma_v_per_speed = -0.1").contains("robot.sigma_v_per_speed"));
        assert!(err_of("[robot]\ndt_s = inf").contains("robot.dt_s"));
        assert!(err_of("actions = []").contains("actions"));
        assert!(err_of("[path]\npoints = [[1.0, 1.0], [1.0, 1.0]]").contains("zero length"));
        assert!(err_of("[mission]\ndelta = -1.0").contains("mission.delta"));
        assert!(err_of("[sensor]\nperiod_s = 0.25").contains("whole multiple"));
        let e = err_of("[[actions]]\nname = \"f\"\nkind = \"forward\"\nspeed_m_per_s = 0.1");
        assert!(e.contains("actions[0].duration_s"), "{e}");
    }

    #[test]
    fn unknown_fields_and_wrong_types_are_rejected() {
        let e = err_of("[sensor]\nmax_rang_m = 20.0");
        assert!(e.contains("max_rang_m"), "{e}");
        let e = err_of("[robot]\ndt_s = \"fast\"");
        assert!(e.contains("dt_s"), "{e}");
        let e = err_of("bogus = 1");
        assert!(e.contains("bogus"), "{e}");
    }
}
