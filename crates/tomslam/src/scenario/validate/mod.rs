//! Validation of a parsed scenario, one function per TOML table, into the checked
//! [`Scenario`]: every number finite and in range, with errors naming the field, the value and
//! what would be valid. The ranges of the numeric fields are those of
//! [`super::fields::FIELDS`], the table the guide's field reference is generated from.

mod actions;
mod checks;
mod collect;
mod filter;
mod limits;
mod mission;
mod path;
mod robot;
mod world;

use self::actions::actions;
use self::checks::invalid;
pub(super) use self::checks::{at_most, non_negative, positive};
use self::collect::collect;
use self::filter::filter;
use self::limits::limits;
use self::mission::{task, waypoints};
use self::path::path;
use self::robot::{robot_noise, sensor, steering};
use self::world::world;
use super::config::ScenarioConfig;
use super::{Robot, Scenario, ScenarioError};

impl ScenarioConfig {
    /// Validates every field into a checked [`Scenario`].
    pub fn validate(&self) -> Result<Scenario, ScenarioError> {
        if self.name.trim().is_empty() {
            return Err(invalid("name", "\"\"", "give the scenario a name"));
        }
        let (dt_s, noise) = robot_noise(self)?;
        let (sensor, association) = sensor(self, dt_s)?;
        let task = task(self)?;
        collect(self)?;
        if !(self.fit.w0_quantile.is_finite() && (0.0..=1.0).contains(&self.fit.w0_quantile)) {
            return Err(invalid(
                "fit.w0_quantile",
                self.fit.w0_quantile.to_string(),
                "must be a quantile between 0 and 1",
            ));
        }
        let world = world(self)?;
        let path = path(self, &world)?;
        let mut task = task;
        task.waypoints_s_m = waypoints(self, &path)?;
        let scenario = Scenario {
            name: self.name.clone(),
            path,
            world,
            robot: Robot {
                dt_s,
                noise,
                steering: steering(self)?,
            },
            sensor,
            association,
            actions: actions(self)?,
            task,
            collect: self.collect.clone(),
            filter: filter(self)?,
            fit: self.fit,
        };
        limits(&scenario)?;
        Ok(scenario)
    }
}
