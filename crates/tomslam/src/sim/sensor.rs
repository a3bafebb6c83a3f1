//! The range-bearing beacon sensor: a laser scanner that detects beacons (Section IV-C:
//! 20 m range, 180° field of view, one scan every 0.3 s).

use crate::geometry::{Pose2, wrap_angle};
use crate::sim::world::World;
use rand::RngExt;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Sensor parameters. The noise `R = diag(σ_r², σ_b²)` is the paper's `d_z` (eq. 3).
///
/// Default noise: `σ_r = 0.03 m`, `σ_b = 0.5°` — a laser scanner with 0.5° resolution
/// locating a beacon from its returns. With this precision the error of a landmark comes
/// mostly from the robot's pose error when it was first seen, not from the sensor, so a
/// revisit that corrects the robot corrects the landmarks ahead too (through the filter's
/// correlations); with a coarser sensor (2°) landmarks first seen far away stay uncertain
/// laterally whatever the robot does, and the filter drifts towards over-confidence (see
/// `tests/ekf_consistency.rs`). The largest entry of `P_rr` is the robot's lateral variance
/// `P_yy`. See `tests/behaviour.rs`.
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

/// One noisy scan from the true `pose`.
///
/// A beacon is detected when its true range is at most `max_range_m`, its true bearing
/// satisfies `|bearing| ≤ fov/2`, and no wall blocks the line of sight. For each detected
/// beacon, in increasing beacon index, two normal samples are drawn (range noise, then bearing
/// noise), so the same seed gives the same observations. The measured bearing is wrapped;
/// the measured range is not clamped (with the default noise it is never near zero).
pub fn scan<R: rand::Rng + ?Sized>(
    world: &World,
    pose: &Pose2,
    sensor: &SensorParams,
    rng: &mut R,
) -> Vec<Observation> {
    let from = pose.position();
    let mut out = Vec::new();
    for (beacon, &b) in world.beacons.iter().enumerate() {
        let d = b - from;
        let range_m = d.norm();
        if range_m > sensor.max_range_m {
            continue;
        }
        let bearing_rad = wrap_angle(d.y.atan2(d.x) - pose.heading_rad);
        if bearing_rad.abs() > 0.5 * sensor.fov_rad || !world.visible(from, b) {
            continue;
        }
        let n_r: f64 = rng.sample(StandardNormal);
        let n_b: f64 = rng.sample(StandardNormal);
        out.push(Observation {
            beacon,
            range_m: range_m + sensor.sigma_range_m * n_r,
            bearing_rad: wrap_angle(bearing_rad + sensor.sigma_bearing_rad * n_b),
        });
    }
    out
}
