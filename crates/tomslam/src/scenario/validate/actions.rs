//! Validation of `[[actions]]`: each action of the set `U`, and the set as a whole.

use super::checks::{count, invalid};
use crate::action::{Action, Motion};
use crate::scenario::ScenarioError;
use crate::scenario::config::{ActionConfig, ActionKind, ScenarioConfig};
use crate::scenario::fields::check_number as check;

/// `[[actions]]`: each valid, names unique, at least one forward action.
pub(super) fn actions(c: &ScenarioConfig) -> Result<Vec<Action>, ScenarioError> {
    if c.actions.is_empty() {
        return Err(invalid(
            "actions",
            "[]",
            "the action set U must not be empty",
        ));
    }
    count(
        "actions",
        c.actions.len(),
        crate::scenario::MAX_ACTIONS,
        "actions (tomslam::scenario::MAX_ACTIONS)",
    )?;
    let mut actions = Vec::with_capacity(c.actions.len());
    for (i, a) in c.actions.iter().enumerate() {
        let action = action(a, i)?;
        if actions.iter().any(|b: &Action| b.name == action.name) {
            return Err(invalid(
                format!("actions[{i}].name"),
                format!("{:?}", action.name),
                "action names must be unique",
            ));
        }
        actions.push(action);
    }
    if !actions
        .iter()
        .any(|a| matches!(a.motion, Motion::Forward { .. }))
    {
        return Err(invalid(
            "actions",
            format!("{} actions", actions.len()),
            "needs at least one forward action, or the destination can never be reached",
        ));
    }
    Ok(actions)
}

fn action(a: &ActionConfig, i: usize) -> Result<Action, ScenarioError> {
    let field = |f: &str| format!("actions[{i}].{f}");
    if a.name.trim().is_empty() {
        return Err(invalid(field("name"), "\"\"", "every action needs a name"));
    }
    match a.kind {
        ActionKind::Forward | ActionKind::Backward => {
            if a.rate_deg_per_s.is_some() {
                return Err(invalid(
                    field("rate_deg_per_s"),
                    a.rate_deg_per_s.unwrap_or_default(),
                    "only rotations have a turn rate; use speed_m_per_s and duration_s",
                ));
            }
            let speed = a.speed_m_per_s.ok_or_else(|| {
                invalid(
                    field("speed_m_per_s"),
                    "missing",
                    "forward/backward actions need a speed",
                )
            })?;
            let duration = a.duration_s.ok_or_else(|| {
                invalid(
                    field("duration_s"),
                    "missing",
                    "forward/backward actions need a duration",
                )
            })?;
            let speed = check(&field("speed_m_per_s"), speed)?;
            let duration = check(&field("duration_s"), duration)?;
            Ok(if a.kind == ActionKind::Forward {
                Action::forward(&a.name, speed, duration)
            } else {
                Action::backward(&a.name, speed, duration)
            })
        }
        ActionKind::Rotate => {
            if a.speed_m_per_s.is_some() || a.duration_s.is_some() {
                return Err(invalid(
                    field("kind"),
                    "\"rotate\"",
                    "a rotation takes only rate_deg_per_s (its duration is 180 / rate)",
                ));
            }
            let rate = a.rate_deg_per_s.ok_or_else(|| {
                invalid(
                    field("rate_deg_per_s"),
                    "missing",
                    "a rotation needs a turn rate",
                )
            })?;
            let rate = check(&field("rate_deg_per_s"), rate)?;
            Ok(Action::rotate(&a.name, rate.to_radians()))
        }
    }
}
