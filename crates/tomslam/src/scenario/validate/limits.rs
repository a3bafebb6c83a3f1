//! The limits across tables: action durations against the integration period and the
//! mission, the sensor period against the mission, and the mission's amount of work.

use super::checks::invalid;
use crate::action::Motion;
use crate::scenario::{Scenario, ScenarioError};

/// Whether `x` is a whole multiple of `unit` (up to rounding).
fn whole_multiple(x: f64, unit: f64) -> bool {
    let r = x / unit;
    r >= 1.0 - 1e-9 && (r - r.round()).abs() <= 1e-6 * r.max(1.0)
}

/// Limits across tables: each action a whole number of integration steps no longer than the
/// mission, the sensor firing within the mission, and the mission a bounded amount of work.
pub(super) fn limits(s: &Scenario) -> Result<(), ScenarioError> {
    let dt = s.robot.dt_s;
    let limit = s.task.time_limit_s;
    for (i, a) in s.actions.iter().enumerate() {
        let field = match a.motion {
            Motion::Rotate { .. } => format!("actions[{i}].rate_deg_per_s"),
            _ => format!("actions[{i}].duration_s"),
        };
        if !whole_multiple(a.duration_s, dt) {
            return Err(invalid(
                field,
                a.duration_s,
                format!(
                    "the action lasts {} s, which must be a whole multiple of robot.dt_s = {dt} (a rotation lasts 180 / rate s)",
                    a.duration_s
                ),
            ));
        }
        if a.duration_s > limit {
            return Err(invalid(
                field,
                a.duration_s,
                format!("the action lasts longer than mission.time_limit_s = {limit} s"),
            ));
        }
    }
    if s.sensor.period_s > limit {
        return Err(invalid(
            "sensor.period_s",
            s.sensor.period_s,
            format!("the sensor would never scan within mission.time_limit_s = {limit} s"),
        ));
    }
    let steps = limit / dt;
    if steps > crate::scenario::MAX_INTEGRATION_STEPS as f64 {
        return Err(invalid(
            "mission.time_limit_s",
            limit,
            format!(
                "with robot.dt_s = {dt} a mission takes up to {steps:.3e} integration steps, more than the limit of {:.0e} (tomslam::scenario::MAX_INTEGRATION_STEPS); lower the time limit or raise dt_s",
                crate::scenario::MAX_INTEGRATION_STEPS as f64
            ),
        ));
    }
    // The collection protocol: a run per forward × backward pair and seed, each logging
    // `steps_per_run` transitions, all kept in memory.
    let count = |f: fn(&Motion) -> bool| s.actions.iter().filter(|a| f(&a.motion)).count();
    let runs = count(|m| matches!(m, Motion::Forward { .. }))
        * count(|m| matches!(m, Motion::Backward { .. }))
        * s.collect.seeds_per_pair;
    let transitions = runs.saturating_mul(s.collect.steps_per_run);
    if transitions > crate::scenario::MAX_COLLECT_TRANSITIONS {
        return Err(invalid(
            "collect.steps_per_run",
            s.collect.steps_per_run,
            format!(
                "{runs} collection runs (forward × backward actions × collect.seeds_per_pair) of {} steps log {transitions} transitions, more than the limit of {} (tomslam::scenario::MAX_COLLECT_TRANSITIONS); lower seeds_per_pair or steps_per_run",
                s.collect.steps_per_run,
                crate::scenario::MAX_COLLECT_TRANSITIONS
            ),
        ));
    }
    Ok(())
}
