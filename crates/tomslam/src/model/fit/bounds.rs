//! The model-error bounds: their shape, the rule for `w_i0`, and their coverage.

use crate::model::ActionModel;
use serde::{Deserialize, Serialize};

/// The shape of the model-error bound the fit gives each action.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundShape {
    /// `|w| ≤ w_i0`, the paper's eq. (10): `w_i0` by the [`W0Rule`] from `|residual|`.
    #[default]
    Constant,
    /// For the forward actions `w ≤ w_i1 p`: `w_i1` by the [`W0Rule`] from the upward errors
    /// `max(0, p_{k+1} − f(p_k)) / p_k` over the fitted rows, so that the share `q` of them
    /// ends at or under `f(p_k) + w_i1 p_k` (one-sided coverage); `w_i0 = 0`. The backward
    /// actions and the rotation get no bound (`w = 0`): only a forward action can carry `p`
    /// over `δ` (in the collections of `paper` no backward step or rotation from `p ≥ 0.002`
    /// ever raised `p`). A margin that grows with `p`, as SLAM's one-step errors do, placed
    /// where it keeps the law within `δ`.
    ForwardProportional,
    /// No model-error bound (`w = 0`, the paper's `w_i0 = 0`), but an admissibility margin on
    /// the forward actions: admissible at `p` only if `f(p) + m_i p ≤ δ`, with `m_i` from the
    /// same upward errors as [`BoundShape::ForwardProportional`]'s `w_i1`. The value function
    /// is the paper's, on the nominal model; the margin keeps a closed loop that re-decides at
    /// every step within `δ` whenever a step's error stays under `m_i p`.
    ForwardMargin,
}

/// How `w_i0` is taken from the residuals.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum W0Rule {
    /// The largest absolute residual (default).
    MaxAbs,
    /// The given quantile (0..1) of the absolute residuals.
    Quantile(f64),
}

/// The empirical coverage of a bound: the share of `data` rows `(p_k, p_{k+1})` with
/// `|f(p_k) − p_{k+1}| ≤ w0`; `None` for no rows. A bound from [`W0Rule::Quantile`]`(q)`
/// covers about the share `q` of the fitted rows, so the DP's worst case over `|w| ≤ w0`
/// (eq. 16) is not a worst case for the other `1 − q`. The one-sided bounds of
/// [`BoundShape::ForwardProportional`] and [`BoundShape::ForwardMargin`] (an action with
/// `w1 > 0` or a margin) count the rows that end at or under `f(p_k) + w1 p_k + m p_k`.
pub fn coverage(action: &ActionModel, data: &[[f64; 2]]) -> Option<f64> {
    let map = &action.p_map;
    if data.is_empty() {
        return None;
    }
    let one_sided = action.w1 > 0.0 || action.margin > 0.0;
    let inside = data
        .iter()
        // A few ulps of slack: `f(p) − p_next` rounds differently from the fit's residual
        // `α p^β − (p_next − p)`, and the row that set the bound must count as inside.
        .filter(|d| {
            let slack = 8.0 * f64::EPSILON * d[0].abs().max(d[1].abs());
            let bound = action.w_at(d[0]) + action.margin * d[0] + slack;
            let error = d[1] - map.eval(d[0]);
            if one_sided {
                error <= bound
            } else {
                error.abs() <= bound
            }
        })
        .count();
    Some(inside as f64 / data.len() as f64)
}

/// `w_i0` from model errors (residuals of either sign) by `rule`: the largest `|r|`, or the
/// `q`-quantile of `|r|` (the `⌈(n − 1)q⌉`-th smallest); 0 for no residuals.
pub fn choose_w0(residuals: &[f64], rule: W0Rule) -> f64 {
    let mut a: Vec<f64> = residuals.iter().map(|r| r.abs()).collect();
    a.sort_by(f64::total_cmp);
    match rule {
        W0Rule::MaxAbs => a.last().copied().unwrap_or(0.0),
        W0Rule::Quantile(q) => {
            let k = ((a.len() as f64 - 1.0) * q).ceil() as usize;
            a.get(k).copied().unwrap_or(0.0)
        }
    }
}
