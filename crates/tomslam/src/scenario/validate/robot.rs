//! Validation of `[robot]` and `[sensor]`: the integration period, the process noise, the
//! path-following gains and the range-bearing sensor.

use super::checks::invalid;
use crate::scenario::config::{AssociationConfig, ScenarioConfig};
use crate::scenario::fields::check_number as check;
use crate::scenario::{ScenarioError, Steering};
use crate::world::{Association, MotionNoise, SensorParams};

/// `[robot]`: the integration period and the process noise.
pub(super) fn robot_noise(c: &ScenarioConfig) -> Result<(f64, MotionNoise), ScenarioError> {
    let r = &c.robot;
    let dt_s = check("robot.dt_s", r.dt_s)?;
    let noise = MotionNoise {
        v_floor_m_per_s: check("robot.sigma_v_floor_m_per_s", r.sigma_v_floor_m_per_s)?,
        v_per_speed: check("robot.sigma_v_per_speed", r.sigma_v_per_speed)?,
        w_floor_rad_per_s: check("robot.sigma_w_floor_deg_per_s", r.sigma_w_floor_deg_per_s)?
            .to_radians(),
        w_per_speed_rad_per_m: check(
            "robot.sigma_w_per_speed_deg_per_m",
            r.sigma_w_per_speed_deg_per_m,
        )?
        .to_radians(),
        w_per_rate: check("robot.sigma_w_per_rate", r.sigma_w_per_rate)?,
        // Variances: the squares of the standard-deviation limits above, per m/s.
        v_var_per_speed_m_per_s: check(
            "robot.sigma_v_var_per_speed_m_per_s",
            r.sigma_v_var_per_speed_m_per_s,
        )?,
        w_var_per_speed_rad2_per_s_m: check(
            "robot.sigma_w_var_per_speed_deg2_per_s_m",
            r.sigma_w_var_per_speed_deg2_per_s_m,
        )?
        .to_radians()
        .to_radians(),
    };
    Ok((dt_s, noise))
}

/// `[robot]`: the path-following gains.
pub(super) fn steering(c: &ScenarioConfig) -> Result<Steering, ScenarioError> {
    let r = &c.robot;
    Ok(Steering {
        gain_per_s: check("robot.steering_gain_per_s", r.steering_gain_per_s)?,
        lookahead_m: check("robot.steering_lookahead_m", r.steering_lookahead_m)?,
        max_rate_rad_per_s: check("robot.max_steering_deg_per_s", r.max_steering_deg_per_s)?
            .to_radians(),
    })
}

/// `[sensor]`: range, field of view, a period that is a whole multiple of `robot.dt_s`, noise
/// and association.
pub(super) fn sensor(
    c: &ScenarioConfig,
    dt_s: f64,
) -> Result<(SensorParams, Association), ScenarioError> {
    let s = &c.sensor;
    let max_range_m = check("sensor.max_range_m", s.max_range_m)?;
    let fov_deg = check("sensor.fov_deg", s.fov_deg)?;
    let period_s = check("sensor.period_s", s.period_s)?;
    let ratio = period_s / dt_s;
    if ratio < 1.0 - 1e-9 || (ratio - ratio.round()).abs() > 1e-6 {
        return Err(invalid(
            "sensor.period_s",
            period_s,
            format!("must be a whole multiple of robot.dt_s = {dt_s}"),
        ));
    }
    let sigma_range_m = check("sensor.sigma_range_m", s.sigma_range_m)?;
    let sigma_bearing_rad = check("sensor.sigma_bearing_deg", s.sigma_bearing_deg)?.to_radians();
    // Checked whatever the association: a scenario switched to nearest neighbour later (a
    // sweep axis) must not meet a bad gate then.
    let gate_chi2 = check("sensor.gate_chi2", s.gate_chi2)?;
    let association = match s.association {
        AssociationConfig::KnownIdentity => Association::KnownIdentity,
        AssociationConfig::NearestNeighbour => Association::NearestNeighbour { gate_chi2 },
    };
    let sensor = SensorParams {
        max_range_m,
        fov_rad: fov_deg.to_radians(),
        period_s,
        sigma_range_m,
        sigma_bearing_rad,
    };
    Ok((sensor, association))
}
