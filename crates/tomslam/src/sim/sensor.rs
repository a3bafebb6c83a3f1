//! The range-bearing beacon sensor: a laser scanner that detects beacons (Section IV-C:
//! 20 m range, 180° field of view, one scan every 0.3 s).

use crate::geometry::{Pose2, wrap_angle};
use crate::sim::world::World;
use rand::RngExt;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

/// Sensor parameters. The noise `R = diag(σ_r², σ_b²)` is the paper's `d_z` (eq. 3).
///
/// Default noise: `σ_r = 0.1 m`, `σ_b = 2°` — a beacon detector on a laser scanner with 0.5°
/// resolution, where a beacon (a reflector of some centimetres) is located from a few
/// returns, with errors from the beacon's size, mixed pixels and the robot's tilt. Chosen
/// (with the default [`crate::sim::MotionNoise`]) so that the error bound grows like the
/// paper's fitted model while the filter stays consistent (a larger bearing noise, e.g. 3°,
/// makes landmarks first seen 20 m away so uncertain laterally that the linearisation makes
/// the filter measurably over-confident); the growth is driven by new beacons first seen up to 20 m ahead,
/// mostly through their bearing error, which makes the robot's lateral variance `P_yy` the
/// largest entry of `P_rr`. See `tests/behaviour.rs`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorParams {
    /// Maximum detection range (m). Default `20`.
    pub max_range_m: f64,
    /// Full field of view, centred on the heading (rad). Default `π` (180°).
    pub fov_rad: f64,
    /// Time between scans (s). Default `0.3`.
    pub period_s: f64,
    /// Range noise standard deviation (m). Default `0.1`.
    pub sigma_range_m: f64,
    /// Bearing noise standard deviation (rad). Default `2°`.
    pub sigma_bearing_rad: f64,
}

impl Default for SensorParams {
    fn default() -> Self {
        Self {
            max_range_m: 20.0,
            fov_rad: std::f64::consts::PI,
            period_s: 0.3,
            sigma_range_m: 0.1,
            sigma_bearing_rad: 2.0_f64.to_radians(),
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
