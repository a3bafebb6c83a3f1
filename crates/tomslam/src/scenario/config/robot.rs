//! `[robot]` and `[sensor]`: the kinematics, the process noise, the path following and the
//! range-bearing sensor with its data association.

use super::serde_helpers::is_zero;
use crate::world::{MotionNoise, SensorParams};
use serde::{Deserialize, Serialize};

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
