//! `[fit]`: how the reproduction fits the error-growth models.

use crate::model::FloorRule;
use crate::model::fit::{BoundShape, Weighting};
use serde::{Deserialize, Serialize};

/// `[fit]`: how the reproduction fits the error-growth models to the collected data.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FitConfig {
    /// The model-error bound `w_i0` of each action as this quantile (0..1) of its
    /// `|residual|` (a rotation's: of its observed `|Δp|`): 0.5, the median, by default; 0 is
    /// the paper's own assumption `w_i0 = 0` (Section IV-A); 1 takes the largest.
    /// `reproduce --w0-quantile` overrides it.
    pub w0_quantile: f64,
    /// How the regression weighs its rows: `"uniform"` (ordinary least squares on the
    /// increments, the paper's nonlinear regression; default) or `"relative"` (each residual
    /// divided by `p_k`: every part of `[floor, δ]` fitted to the same relative accuracy; see
    /// [`crate::model::fit`]).
    pub weighting: Weighting,
    /// The fitted power laws' rule at the floor 0.0005: `"paper"` (`p` below it maps to it,
    /// the paper's `f_i`; default) or `"continuous"` (below it an action acts as from it, and
    /// no action takes `p` under it; see [`crate::model::FloorRule`]).
    pub floor: FloorRule,
    /// The shape of the model-error bound: `"constant"` (`|w| ≤ w_i0` for every action,
    /// eq. 10; default) or `"forward_proportional"` (`w ≤ w_i1 p` for the forward actions,
    /// with `w_i1` the `w0_quantile` of their upward errors relative to `p_k`, and no bound
    /// on the others; see [`crate::model::fit::BoundShape`]).
    pub bound: BoundShape,
}

impl Default for FitConfig {
    fn default() -> Self {
        Self {
            w0_quantile: 0.5,
            weighting: Weighting::Uniform,
            floor: FloorRule::Paper,
            bound: BoundShape::Constant,
        }
    }
}
