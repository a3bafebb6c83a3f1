//! `[mission]`: the error bound, its limit, the time limit, the source of `d_k` and the
//! waypoints.

use super::serde_helpers::exact_arrays;
use crate::metric::ErrorMetric;
use serde::{Deserialize, Serialize};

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
