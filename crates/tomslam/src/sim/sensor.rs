//! The noisy range-bearing beacon scan of the simulation (the sensor model is
//! [`crate::world::sensor`]).

use crate::geometry::{Pose2, wrap_angle};
use crate::world::{Observation, SensorParams, World, detects};
use rand::RngExt;
use rand_distr::StandardNormal;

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
    let mut out = Vec::new();
    for (beacon, &b) in world.beacons.iter().enumerate() {
        let Some((range_m, bearing_rad)) = detects(world, sensor, pose, b) else {
            continue;
        };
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
