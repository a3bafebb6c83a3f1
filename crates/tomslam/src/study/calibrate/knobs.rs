//! The knobs: the simulator parameters a calibration may change, their bounds, and a
//! candidate scenario with them set.

use super::error::CalibrateError;
use crate::scenario::ScenarioConfig;
use crate::scenario::edit;
use serde::Serialize;

/// A simulator parameter the calibration may change.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Knob {
    /// `robot.sigma_v_var_per_speed_m_per_s`: speed-noise variance per unit speed (m/s).
    VVarPerSpeed,
    /// `robot.sigma_w_var_per_speed_deg2_per_s_m`: turn-rate-noise variance per unit speed.
    WVarPerSpeed,
    /// Factor on `robot.sigma_v_per_speed` and `robot.sigma_w_per_speed_deg_per_m` (the
    /// standard deviations that grow with speed), relative to the base scenario.
    SpeedNoiseScale,
    /// Factor on `robot.sigma_v_floor_m_per_s` and `robot.sigma_w_floor_deg_per_s` (the noise
    /// that grows with time, not distance), relative to the base scenario.
    FloorNoiseScale,
    /// Factor on `sensor.sigma_range_m` and `sensor.sigma_bearing_deg`, relative to the base.
    SensorNoiseScale,
    /// `sensor.max_range_m` (m).
    MaxRange,
    /// Factor on the depth of the beacon-recess fins (walls shorter than 1 m), relative to the
    /// base; below 0.01 the fins are removed.
    FinDepthScale,
    /// `filter.fuse_min_travel_m` (m): the travel after which the filter fuses a beacon again.
    FuseMinTravel,
}

impl Knob {
    /// Every knob.
    pub const ALL: [Knob; 8] = [
        Knob::VVarPerSpeed,
        Knob::WVarPerSpeed,
        Knob::SpeedNoiseScale,
        Knob::FloorNoiseScale,
        Knob::SensorNoiseScale,
        Knob::MaxRange,
        Knob::FinDepthScale,
        Knob::FuseMinTravel,
    ];

    /// The knob's name on the command line and in results.
    pub fn name(self) -> &'static str {
        match self {
            Knob::VVarPerSpeed => "v_var_per_speed",
            Knob::WVarPerSpeed => "w_var_per_speed",
            Knob::SpeedNoiseScale => "speed_noise_scale",
            Knob::FloorNoiseScale => "floor_noise_scale",
            Knob::SensorNoiseScale => "sensor_noise_scale",
            Knob::MaxRange => "max_range",
            Knob::FinDepthScale => "fin_depth_scale",
            Knob::FuseMinTravel => "fuse_min_travel",
        }
    }

    /// The knob of a name.
    pub fn parse(name: &str) -> Result<Knob, CalibrateError> {
        Knob::ALL
            .into_iter()
            .find(|k| k.name() == name.trim())
            .ok_or_else(|| CalibrateError::UnknownKnob(name.to_owned()))
    }

    /// What the value means, with its unit.
    pub fn meaning(self) -> &'static str {
        match self {
            Knob::VVarPerSpeed => "robot.sigma_v_var_per_speed_m_per_s (m/s)",
            Knob::WVarPerSpeed => "robot.sigma_w_var_per_speed_deg2_per_s_m (deg²/(s·m))",
            Knob::SpeedNoiseScale => {
                "factor on robot.sigma_v_per_speed and robot.sigma_w_per_speed_deg_per_m"
            }
            Knob::FloorNoiseScale => {
                "factor on robot.sigma_v_floor_m_per_s and robot.sigma_w_floor_deg_per_s"
            }
            Knob::SensorNoiseScale => "factor on sensor.sigma_range_m and sensor.sigma_bearing_deg",
            Knob::MaxRange => "sensor.max_range_m (m)",
            Knob::FinDepthScale => "factor on the depth of the beacon-recess fins",
            Knob::FuseMinTravel => "filter.fuse_min_travel_m (m)",
        }
    }

    /// Bounds of the value.
    pub fn bounds(self) -> [f64; 2] {
        match self {
            Knob::VVarPerSpeed => [1e-7, 0.1],
            Knob::WVarPerSpeed => [1e-4, 1e3],
            Knob::SpeedNoiseScale | Knob::FloorNoiseScale | Knob::SensorNoiseScale => [1e-3, 10.0],
            Knob::MaxRange => [1.0, 50.0],
            Knob::FinDepthScale => [0.0, 1.6],
            Knob::FuseMinTravel => [0.005, 2.0],
        }
    }

    /// Whether the search moves in `ln value` (else in the value).
    pub(super) fn logarithmic(self) -> bool {
        !matches!(self, Knob::FinDepthScale)
    }

    /// Where the search starts when the base scenario gives no usable value.
    pub(super) fn default_start(self) -> f64 {
        match self {
            Knob::VVarPerSpeed => 2e-3,
            Knob::WVarPerSpeed => 2.0,
            Knob::SpeedNoiseScale
            | Knob::FloorNoiseScale
            | Knob::SensorNoiseScale
            | Knob::FinDepthScale => 1.0,
            Knob::MaxRange => 20.0,
            Knob::FuseMinTravel => 0.1,
        }
    }

    /// The knob's value in `base` (scale knobs are 1 by definition).
    pub(super) fn base_value(self, base: &ScenarioConfig) -> f64 {
        match self {
            Knob::VVarPerSpeed => base.robot.sigma_v_var_per_speed_m_per_s,
            Knob::WVarPerSpeed => base.robot.sigma_w_var_per_speed_deg2_per_s_m,
            Knob::MaxRange => base.sensor.max_range_m,
            Knob::FuseMinTravel => base.filter.fuse_min_travel_m,
            Knob::SpeedNoiseScale
            | Knob::FloorNoiseScale
            | Knob::SensorNoiseScale
            | Knob::FinDepthScale => 1.0,
        }
    }

    /// Sets the knob to `value` in `config` (a copy of `base`).
    fn apply(self, config: &mut ScenarioConfig, base: &ScenarioConfig, value: f64) {
        match self {
            Knob::VVarPerSpeed => config.robot.sigma_v_var_per_speed_m_per_s = value,
            Knob::WVarPerSpeed => config.robot.sigma_w_var_per_speed_deg2_per_s_m = value,
            Knob::SpeedNoiseScale => edit::scale_speed_noise(&mut config.robot, &base.robot, value),
            Knob::FloorNoiseScale => edit::scale_floor_noise(&mut config.robot, &base.robot, value),
            Knob::SensorNoiseScale => {
                edit::scale_sensor_noise(&mut config.sensor, &base.sensor, value);
            }
            Knob::MaxRange => config.sensor.max_range_m = value,
            Knob::FinDepthScale => {
                config.world.walls = edit::scale_fin_walls(&base.world.walls, value);
            }
            Knob::FuseMinTravel => config.filter.fuse_min_travel_m = value,
        }
    }
}

/// The base config with the knobs set to `values` and the name set.
pub fn candidate(
    base: &ScenarioConfig,
    knobs: &[Knob],
    values: &[f64],
    name: &str,
) -> Result<ScenarioConfig, CalibrateError> {
    let mut c = base.clone();
    for (k, v) in knobs.iter().zip(values) {
        k.apply(&mut c, base, *v);
    }
    c.name = name.to_owned();
    c.validate()?;
    Ok(c)
}
