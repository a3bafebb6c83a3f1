//! One action of a model (`ActionModel`): kinematics, error map and model-error bound.

use super::p_map::PMap;
use crate::action::Action;
use serde::{Deserialize, Serialize};

/// One action of the model: kinematics, error map `f_i` and model-error bound `w_i0`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActionModel {
    /// Kinematics: `g_i`, `T(ū^i)` and the heading rules (eqs. 20–23).
    pub action: Action,
    /// `f_i` of eq. (9), on magnitudes.
    pub p_map: PMap,
    /// `w_i0 ≥ 0` of eq. (10) (units of `p`; default 0).
    #[serde(default)]
    pub w0: f64,
    /// `w_i1 ≥ 0`: a part of the model-error bound proportional to `p`, so that
    /// `|w_i| ≤ w_i0 + w_i1 p` (dimensionless; default 0, the paper's constant bound of
    /// eq. 10). SLAM's one-step errors spread about in proportion to `p`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub w1: f64,
    /// `m_i ≥ 0`: an admissibility margin proportional to `p`. The action is admissible at
    /// `p` only if every outcome stays at or under `δ − m_i p`, i.e. `f_i(p) + w_i0 + w_i1 p +
    /// m_i p ≤ δ` (eq. 14 with a margin; dimensionless; default 0). Unlike `w_i1` it leaves the
    /// dynamics and so the value function's cost-to-go alone: a closed loop that re-decides
    /// from the measured `p` at every step keeps `p ≤ δ` as long as each step's model error
    /// stays under `m_i p`.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub margin: f64,
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

impl ActionModel {
    /// The model-error bound at `p`: `w_i0 + w_i1 p`.
    pub fn w_at(&self, p: f64) -> f64 {
        self.w0 + self.w1 * p
    }

    /// Whether the action is admissible at `p` under `δ` (eq. 14 with the margin): its worst
    /// outcome `f(p) + w(p)` plus `m_i p` stays at or under `δ`.
    pub fn admissible_at(&self, p: f64, delta: f64) -> bool {
        self.p_map.eval(p) + self.w_at(p) + self.margin * p <= delta
    }

    /// `g_i(d)` of eq. (11) (m).
    pub fn g(&self, d_m: f64) -> f64 {
        d_m + self.action.delta_d_m()
    }
}
