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
            let worst = |p: f64| a.p_map.eval(p) + a.w_at(p);
            let forward_reach_m = match a.action.motion {
                Motion::Forward { .. } => {
                    let step = -a.action.delta_d_m();
                    let max_steps = (d0_m / step).ceil() as usize;
                    let mut p = p0;
                    let mut steps = 0;
                    while steps < max_steps && a.admissible_at(p, delta) {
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

/// The progress ratio at `δ`: the most any backward action lowers `p` per metre driven at
/// `p = δ` in the worst case (`δ − f_i(δ) − w_i0`, per metre of its step), over the least any
/// forward action raises it per metre (`f_i(δ) + w_i0 − δ`, per metre). Above 1, a cycle of
/// driving back and forward again at `δ` loses less distance than it gains, so the model can
/// make progress where `p` is at its limit; below 1 it cannot. `None` without both a forward
/// and a backward action, or when no forward action raises `p` at `δ`.
///
/// The paper's published model has 1.125 (back7.5 against fwd7.5, with `w_i0 = 0`): a model
/// error of a few 1e-4 per step on the backward actions takes it below 1.
pub fn progress_ratio(model: &Model, delta: f64) -> Option<f64> {
    let per_metre = |a: &super::ActionModel| {
        let step = a.action.delta_d_m().abs();
        (step > 0.0).then(|| (a.p_map.eval(delta) - delta + a.w_at(delta)) / step)
    };
    let growth = model
        .actions
        .iter()
        .filter(|a| matches!(a.action.motion, Motion::Forward { .. }))
        .filter_map(per_metre)
        .fold(f64::INFINITY, f64::min);
    let shrink = model
        .actions
        .iter()
        .filter(|a| matches!(a.action.motion, Motion::Backward { .. }))
        .filter_map(per_metre)
        .map(|c| -c)
        .fold(f64::NEG_INFINITY, f64::max);
    (growth.is_finite() && growth > 0.0 && shrink.is_finite()).then(|| shrink / growth)
}
