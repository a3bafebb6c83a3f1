//! The range-bearing beacon sensor as both the simulator and the filter model it (Section IV-C:
//! a laser scanner, 20 m range, 180° field of view, one scan every 0.3 s):
//!
//! * what it detects: [`detects`] — within range, inside the field of view, line of sight;
//! * observation `h` (eq. 3): range and bearing of a landmark `(l_x, l_y)` seen from
//!   `(x, y, φ)`: `r = ‖l − p‖`, `b = wrap(atan2(l_y − y, l_x − x) − φ)`, and its Jacobians;
//! * inverse observation `g`: the landmark from a pose and a measurement,
//!   `l = p + r·(cos(φ + b), sin(φ + b))`, used to initialise new landmarks;
//! * how observations are associated with mapped landmarks ([`Association`]).

use super::World;
use crate::geometry::{Pose2, wrap_angle};
use nalgebra::{Matrix2, Matrix2x3, Point2, Vector2};
use serde::{Deserialize, Serialize};

/// Sensor parameters. The noise `R = diag(σ_r², σ_b²)` is the paper's `d_z` (eq. 3).
///
/// Default noise: `σ_r = 0.03 m`, `σ_b = 0.5°` — a laser scanner with 0.5° resolution
/// locating a beacon from its returns. With this precision the error of a landmark comes
/// mostly from the robot's pose error when it was first seen, not from the sensor, so a
/// revisit that corrects the robot corrects the landmarks ahead too (through the filter's
/// correlations); with a coarser sensor (2°) landmarks first seen far away stay uncertain
/// laterally whatever the robot does, and the filter drifts towards over-confidence (see
/// `tests/it/ekf_consistency.rs`). The largest entry of `P_rr` is the robot's lateral variance
/// `P_yy`. See `tests/it/behaviour.rs`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorParams {
    /// Maximum detection range (m). Default `20`.
    pub max_range_m: f64,
    /// Full field of view, centred on the heading (rad). Default `π` (180°).
    pub fov_rad: f64,
    /// Time between scans (s). Default `0.3`.
    pub period_s: f64,
    /// Range noise standard deviation (m). Default `0.03`.
    pub sigma_range_m: f64,
    /// Bearing noise standard deviation (rad). Default `0.5°`.
    pub sigma_bearing_rad: f64,
}

impl Default for SensorParams {
    fn default() -> Self {
        Self {
            max_range_m: 20.0,
            fov_rad: std::f64::consts::PI,
            period_s: 0.3,
            sigma_range_m: 0.03,
            sigma_bearing_rad: 0.5_f64.to_radians(),
        }
    }
}

/// One detected beacon: its identity and its noisy range and bearing (bearing relative to the
/// robot heading, counter-clockwise, wrapped into `[-π, π)`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// Index of the beacon in [`World::beacons`].
    pub beacon: usize,
    /// Measured range (m).
    pub range_m: f64,
    /// Measured bearing (rad).
    pub bearing_rad: f64,
}

/// Least range (m) at which the sensor detects a beacon. A laser has a blind zone of a few
/// centimetres, and a range within a few noise standard deviations of 0 would be measured
/// below the filter's [`crate::ekf::MIN_RANGE_M`] (or negative) and stop the mission: a robot
/// on an occupancy-grid map, which keeps only its radius from the walls, can pass over a
/// beacon mounted on one.
pub const MIN_DETECTION_RANGE_M: f64 = 0.2;

/// Range and bearing of `point` if the sensor at `pose` detects it: range at least
/// [`MIN_DETECTION_RANGE_M`] and at most `max_range_m`, `|bearing| ≤ fov/2` and no wall of
/// `world` blocking the line of sight.
/// The simulator asks this of the true beacons from the true pose; a planner asks it of the
/// mapped beacons from the estimated pose.
pub fn detects(
    world: &World,
    sensor: &SensorParams,
    pose: &Pose2,
    point: Point2<f64>,
) -> Option<(f64, f64)> {
    let from = pose.position();
    let d = point - from;
    let range_m = d.norm();
    if range_m > sensor.max_range_m || range_m < MIN_DETECTION_RANGE_M {
        return None;
    }
    let bearing_rad = wrap_angle(d.y.atan2(d.x) - pose.heading_rad);
    if bearing_rad.abs() > 0.5 * sensor.fov_rad || !world.visible(from, point) {
        return None;
    }
    Some((range_m, bearing_rad))
}

/// How observations are matched to mapped landmarks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Association {
    /// The beacon index of each observation names its landmark (default).
    #[default]
    KnownIdentity,
    /// Match each observation to the mapped landmark with the smallest Mahalanobis distance
    /// `d²` if `d² ≤ gate_chi2` (e.g. `9.21`, the 99 % point of χ²₂). If `d²` exceeds
    /// [`crate::ekf::NEW_LANDMARK_GATE_FACTOR`]` · gate_chi2` for every mapped landmark, the observation
    /// initialises a new landmark; in between it is ambiguous and rejected (without this
    /// margin, the 1 % of correct matches that fall outside a 99 % gate would each create a
    /// duplicate landmark).
    NearestNeighbour {
        /// Gate on `d²` (dimensionless, χ² with 2 degrees of freedom).
        gate_chi2: f64,
    },
}

/// The observation `h(pose, landmark) = [range_m, bearing_rad]` (bearing wrapped).
pub fn observation(pose: &Pose2, landmark: &Point2<f64>) -> Vector2<f64> {
    let dx = landmark.x - pose.x_m;
    let dy = landmark.y - pose.y_m;
    Vector2::new(dx.hypot(dy), wrap_angle(dy.atan2(dx) - pose.heading_rad))
}

/// Jacobians `(H_pose, H_landmark)` (2×3, 2×2) of [`observation`]. With `Δ = l − p`,
/// `q = ‖Δ‖²`, `r = √q`:
///
/// `H_landmark = [[Δx/r, Δy/r], [−Δy/q, Δx/q]]` and `H_pose = [−H_landmark, [0, −1]ᵀ]`.
///
/// Singular at `r = 0`; the filter refuses ranges below [`crate::ekf::MIN_RANGE_M`] before
/// calling it.
pub fn observation_jacobians(
    pose: &Pose2,
    landmark: &Point2<f64>,
) -> (Matrix2x3<f64>, Matrix2<f64>) {
    let dx = landmark.x - pose.x_m;
    let dy = landmark.y - pose.y_m;
    let q = dx * dx + dy * dy;
    let r = q.sqrt();
    let h_l = Matrix2::new(dx / r, dy / r, -dy / q, dx / q);
    let h_p = Matrix2x3::new(-dx / r, -dy / r, 0.0, dy / q, -dx / q, -1.0);
    (h_p, h_l)
}

/// The inverse observation `g(pose, z) = p + r·(cos(φ + b), sin(φ + b))` with
/// `z = [range_m, bearing_rad]`.
pub fn inverse_observation(pose: &Pose2, z: &Vector2<f64>) -> Point2<f64> {
    let (s, c) = (pose.heading_rad + z[1]).sin_cos();
    Point2::new(pose.x_m + z[0] * c, pose.y_m + z[0] * s)
}

/// Jacobians `(G_v, G_z)` (2×3, 2×2) of [`inverse_observation`] with respect to the pose and
/// the measurement; with `θ = φ + b`:
///
/// `G_v = [[1, 0, −r·sin θ], [0, 1, r·cos θ]]`, `G_z = [[cos θ, −r·sin θ], [sin θ, r·cos θ]]`.
pub fn inverse_observation_jacobians(
    pose: &Pose2,
    z: &Vector2<f64>,
) -> (Matrix2x3<f64>, Matrix2<f64>) {
    let (s, c) = (pose.heading_rad + z[1]).sin_cos();
    let r = z[0];
    let g_v = Matrix2x3::new(1.0, 0.0, -r * s, 0.0, 1.0, r * c);
    let g_z = Matrix2::new(c, -r * s, s, r * c);
    (g_v, g_z)
}
