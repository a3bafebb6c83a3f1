//! What a model allows, action by action, in words: how far each forward action drives from
//! the start before its worst case `f_i(p) + w_i0` passes `δ`, and what every action does to
//! `p` at `δ` in the worst case. When the DP finds no law from the start, this says which
//! action is the obstacle (a fitted model whose slowest forward action cannot reach the first
//! revisit, a backward action that cannot lower `p`, a rotation bound that eats the margin).

use super::Model;
use crate::action::Motion;

/// One action's reach under a model.
#[derive(Clone, Debug, PartialEq)]
pub struct ActionReach {
    /// Action name.
    pub name: String,
    /// For a forward action: the distance (m) it drives from the start, repeated, before the
    /// worst case passes `δ` (capped at `d0`). `None` for other actions.
    pub forward_reach_m: Option<f64>,
    /// The worst-case change of `p` at `p = δ`: `f_i(δ) + w_i0 − δ` (negative: the action
    /// lowers `p` there whatever the model error).
    pub worst_change_at_delta: f64,
}

/// Each action's [`ActionReach`] for the problem `(δ, p0, d0)`.
pub fn reach(model: &Model, delta: f64, p0: f64, d0_m: f64) -> Vec<ActionReach> {
    model
        .actions
        .iter()
        .map(|a| {
            let worst = |p: f64| a.p_map.eval(p) + a.w0;
            let forward_reach_m = match a.action.motion {
                Motion::Forward { .. } => {
                    let step = -a.action.delta_d_m();
                    let max_steps = (d0_m / step).ceil() as usize;
                    let mut p = p0;
                    let mut steps = 0;
                    while steps < max_steps && worst(p) <= delta {
                        p = worst(p);
                        steps += 1;
                    }
                    Some((steps as f64 * step).min(d0_m))
                }
                _ => None,
            };
            ActionReach {
                name: a.action.name.clone(),
                forward_reach_m,
                worst_change_at_delta: worst(delta) - delta,
            }
        })
        .collect()
}

/// [`reach`] as one line per action, for error messages.
pub fn describe_reach(model: &Model, delta: f64, p0: f64, d0_m: f64) -> String {
    reach(model, delta, p0, d0_m)
        .iter()
        .map(|r| match r.forward_reach_m {
            Some(m) => format!(
                "{}: drives {m:.2} of {d0_m:.2} m from the start within δ; worst change at δ {:+.2e}",
                r.name, r.worst_change_at_delta
            ),
            None => format!(
                "{}: worst change at δ {:+.2e}{}",
                r.name,
                r.worst_change_at_delta,
                if r.worst_change_at_delta > 0.0 {
                    " (raises p even at δ)"
                } else {
                    ""
                }
            ),
        })
        .collect::<Vec<_>>()
        .join("\n  ")
}
