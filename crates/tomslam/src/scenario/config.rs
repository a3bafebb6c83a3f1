//! The scenario file as parsed: one struct per TOML table, every field with its unit and
//! default (the embedded corridor's value), unknown fields rejected.

use super::ScenarioError;
use crate::action::{Action, Motion};
use crate::metric::ErrorMetric;
use crate::model::FloorRule;
use crate::model::fit::{BoundShape, Weighting};
use crate::world::{MotionNoise, SensorParams, World};
use serde::{Deserialize, Deserializer, Serialize};

/// A list of fixed-size number arrays (`[x, y]` points, `[x1, y1, x2, y2]` walls) in which an
/// array of any other length is an error naming its index, rather than silently truncated.
fn exact_arrays<'de, D: Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Vec<[f64; N]>, D::Error> {
    let items: Vec<Vec<f64>> = Vec::deserialize(d)?;
    items
        .into_iter()
        .enumerate()
        .map(|(i, v)| {
            <[f64; N]>::try_from(v.as_slice()).map_err(|_| {
                serde::de::Error::custom(format!(
                    "item [{i}] has {} numbers; expected {N}",
                    v.len()
                ))
            })
        })
        .collect()
}

/// A whole scenario file, as parsed (unchecked). See [`super::CORRIDOR_TOML`] for a commented example.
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

// serde's `skip_serializing_if` passes a reference.
#[allow(clippy::trivially_copy_pass_by_ref)]
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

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
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<std::path::PathBuf>,
}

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
    /// Linear-velocity noise *variance* per unit speed (m/s), added to `σ_v²`:
    /// `σ_v² = (floor + k·|v|)² + c·|v|`, so the odometry error's variance grows per metre
    /// driven, the same at every speed. Default 0 (omitted when 0).
    #[serde(skip_serializing_if = "is_zero")]
    pub sigma_v_var_per_speed_m_per_s: f64,
    /// Angular-velocity noise *variance* per unit linear speed (deg²/(s·m)), added to `σ_ω²`
    /// the same way. Default 0 (omitted when 0).
    #[serde(skip_serializing_if = "is_zero")]
    pub sigma_w_var_per_speed_deg2_per_s_m: f64,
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
    /// Stops `[x, y]` (m) on the path before its end, in the order the path passes them: the
    /// mission is a sequence of legs, each a minimal-time problem to the next stop (the last
    /// one to the path's end). Default none: one leg, the whole path.
    #[serde(
        default,
        deserialize_with = "exact_arrays",
        skip_serializing_if = "Vec::is_empty"
    )]
    pub waypoints: Vec<[f64; 2]>,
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

/// `[fit]`: how the reproduction fits the error-growth models to the collected data.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FitConfig {
    /// The model-error bound `w_i0` of each action as this quantile (0..1) of its
    /// `|residual|` (a rotation's: of its observed `|Δp|`): 0.5, the median, by default; 0 is
    /// the paper's own assumption `w_i0 = 0` (Section IV-A); 1 takes the largest.
    /// `reproduce --w0-quantile` overrides it.
    pub w0_quantile: f64,
    /// How the regression weighs its rows: `"uniform"` (ordinary least squares on the
    /// increments, the paper's nonlinear regression; default) or `"relative"` (each residual
    /// divided by `p_k`: every part of `[floor, δ]` fitted to the same relative accuracy; see
    /// [`crate::model::fit`]).
    pub weighting: Weighting,
    /// The fitted power laws' rule at the floor 0.0005: `"paper"` (`p` below it maps to it,
    /// the paper's `f_i`; default) or `"continuous"` (below it an action acts as from it, and
    /// no action takes `p` under it; see [`crate::model::FloorRule`]).
    pub floor: FloorRule,
    /// The shape of the model-error bound: `"constant"` (`|w| ≤ w_i0` for every action,
    /// eq. 10; default) or `"forward_proportional"` (`w ≤ w_i1 p` for the forward actions,
    /// with `w_i1` the `w0_quantile` of their upward errors relative to `p_k`, and no bound
    /// on the others; see [`crate::model::fit::BoundShape`]).
    pub bound: BoundShape,
}

impl Default for FitConfig {
    fn default() -> Self {
        Self {
            w0_quantile: 0.5,
            weighting: Weighting::Uniform,
            floor: FloorRule::Paper,
            bound: BoundShape::Constant,
        }
    }
}

/// `[filter]`: which EKF-SLAM variant the closed loop runs, and which observations it fuses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FilterConfig {
    /// Where the filter evaluates its Jacobians: `"standard"` (at the latest estimate, the
    /// textbook EKF; default), `"first_estimates"` (the first-estimates Jacobian EKF of
    /// Huang, Mourikis & Roumeliotis, consistent on long explorations; see [`crate::ekf`]) or
    /// `"ideal"` (at the true state: a simulation-only reference).
    pub jacobians: Jacobians,
    /// An observation of a beacon is fused only if the robot has driven at least this far
    /// (m, odometry) since the filter last fused one of that beacon: repeated observations
    /// from one viewpoint are not independent (see [`crate::ekf::gate`]). 0 (default): every
    /// observation.
    #[serde(skip_serializing_if = "is_zero")]
    pub fuse_min_travel_m: f64,
    /// With `fuse_min_travel_m` > 0, a beacon is also fused again once the robot has turned
    /// at least this much (degrees, odometry `Σ|ω|·dt`) since the filter last fused it, as
    /// SLAM front ends do (0.5 rad in Karto, slam_toolbox and GMapping); turning on the spot
    /// then fuses each beacon in view once per this angle. 0 (default): turning never
    /// re-admits a beacon, and a long turn on the spot fuses nothing.
    #[serde(skip_serializing_if = "is_zero")]
    pub fuse_min_turn_deg: f64,
    /// The SLAM back end: `"ekf"` (the EKF with the Jacobians above; default) or
    /// `"smoother"` (a factor-graph smoother over keyframe poses and landmarks, relinearised
    /// as it goes; see [`crate::smoother`]).
    #[serde(skip_serializing_if = "Backend::is_ekf")]
    pub backend: Backend,
}

/// Which SLAM back end the closed loop runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Backend {
    /// The EKF ([`crate::ekf`]), with the scenario's Jacobians.
    #[default]
    Ekf,
    /// The smoother ([`crate::smoother`]).
    Smoother,
}

impl Backend {
    /// The name used in scenario files and reports: `ekf` or `smoother`.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Ekf => "ekf",
            Backend::Smoother => "smoother",
        }
    }

    // serde's `skip_serializing_if` passes a reference.
    #[allow(clippy::trivially_copy_pass_by_ref)]
    fn is_ekf(&self) -> bool {
        *self == Backend::Ekf
    }
}

impl std::fmt::Display for Backend {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Where the EKF evaluates the Jacobians of its motion and observation models.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Jacobians {
    /// At the latest estimate: motion Jacobians at the updated pose, observation Jacobians at
    /// the current robot and landmark estimates (the textbook EKF).
    #[default]
    Standard,
    /// First-estimates Jacobians (FEJ-EKF): motion Jacobians from the propagated poses,
    /// observation Jacobians at the robot's propagated pose and each landmark's first
    /// estimate.
    FirstEstimates,
    /// The ideal EKF, a simulation-only diagnostic: every Jacobian at the true state (the true
    /// pose before each motion step and at each scan, the true beacon positions), which only a
    /// simulation knows. It is the reference of consistency (Huang & Dissanayake 2007; Huang,
    /// Mourikis & Roumeliotis 2008). Where the truth is not given, as in the planner's
    /// prediction, it linearises at the estimate like [`Jacobians::Standard`].
    Ideal,
}

impl Jacobians {
    /// The variants a robot can run, standard first.
    pub const ALL: [Jacobians; 2] = [Jacobians::Standard, Jacobians::FirstEstimates];

    /// [`Jacobians::ALL`] and the ideal EKF, the reference of consistency in simulation.
    pub const WITH_IDEAL: [Jacobians; 3] = [
        Jacobians::Standard,
        Jacobians::FirstEstimates,
        Jacobians::Ideal,
    ];

    /// The name used in scenario files and reports: `standard`, `first_estimates` or
    /// `ideal`.
    pub fn name(self) -> &'static str {
        match self {
            Jacobians::Standard => "standard",
            Jacobians::FirstEstimates => "first_estimates",
            Jacobians::Ideal => "ideal",
        }
    }
}

impl std::fmt::Display for Jacobians {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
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
            filter: FilterConfig::default(),
            fit: FitConfig::default(),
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
            map: None,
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
            sigma_v_var_per_speed_m_per_s: n.v_var_per_speed_m_per_s,
            sigma_w_var_per_speed_deg2_per_s_m: n
                .w_var_per_speed_rad2_per_s_m
                .to_degrees()
                .to_degrees(),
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
            waypoints: Vec::new(),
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
}

impl ScenarioConfig {
    /// Parses a TOML document; omitted fields take the corridor's values.
    pub fn from_toml_str(text: &str) -> Result<Self, ScenarioError> {
        toml::from_str(text).map_err(|e| ScenarioError::Parse(e.to_string().trim().to_owned()))
    }

    /// The config of an embedded scenario by name (see [`super::EMBEDDED`]), or `None`.
    pub fn embedded(name: &str) -> Option<Result<Self, ScenarioError>> {
        super::EMBEDDED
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
            && super::embedded_map_name(map).is_none()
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
