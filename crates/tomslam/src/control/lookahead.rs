//! One-step look-ahead control on a predictor of the next error bound.

use super::{ControlError, Controller, DecisionContext};
use serde::Serialize;

/// Predicts the next error bound `p_{k+1}` for an action index and the current `p_k`.
pub type Predictor = std::sync::Arc<dyn Fn(usize, f64) -> f64 + Send + Sync>;

/// Which one-step rule a [`Lookahead`] controller follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LookaheadRule {
    /// Feder et al.'s local rule: the allowed action with the smallest predicted `p_{k+1}`.
    /// In a corridor that is almost always a backward action or a rotation, so the robot
    /// never gets to the destination — the failure the paper's introduction describes.
    MinError,
    /// Greedy progress: among allowed actions whose predicted `p_{k+1} ≤ δ`, the one that
    /// brings the robot closest to the destination (a rotation counts as no progress); ties go
    /// to the smaller predicted `p`. Where no action keeps `p ≤ δ` it takes the one with the
    /// smallest predicted `p`. It has no plan for *when* to turn back, so it drives forward
    /// until blocked, then can spin in place: facing the start, a rotation (no progress)
    /// beats backing up (negative progress), and facing the destination with `p` near `δ` no
    /// forward action is allowed, so it rotates again.
    MaxProgress,
}

/// A one-step look-ahead controller in the spirit of Feder et al. (the paper's ref. \[4\]): it
/// evaluates each allowed action by the error-bound model's prediction for the next step only.
pub struct Lookahead {
    rule: LookaheadRule,
    predict: Predictor,
}

impl Lookahead {
    /// A look-ahead controller using `predict` for `p_{k+1}`.
    pub fn new(rule: LookaheadRule, predict: Predictor) -> Self {
        Self { rule, predict }
    }
}

impl Controller for Lookahead {
    fn name(&self) -> String {
        match self.rule {
            LookaheadRule::MinError => "lookahead(min error)".to_owned(),
            LookaheadRule::MaxProgress => "lookahead(max progress)".to_owned(),
        }
    }

    fn choose(&mut self, ctx: &DecisionContext<'_>) -> Result<usize, ControlError> {
        let scored: Vec<(usize, f64, f64)> = ctx
            .allowed()
            .map(|i| (i, (self.predict)(i, ctx.p), -ctx.actions[i].delta_d_m()))
            .collect();
        let min_error = scored
            .iter()
            .min_by(|a, b| a.1.total_cmp(&b.1).then(b.2.total_cmp(&a.2)))
            .map(|s| s.0);
        let chosen = match self.rule {
            LookaheadRule::MinError => min_error,
            LookaheadRule::MaxProgress => scored
                .iter()
                .filter(|s| s.1 <= ctx.delta)
                .max_by(|a, b| a.2.total_cmp(&b.2).then(b.1.total_cmp(&a.1)))
                .map(|s| s.0)
                .or(min_error),
        };
        chosen.ok_or_else(|| ControlError::NoAdmissibleAction {
            p: ctx.p,
            d_m: ctx.d_m,
            heading: ctx.heading,
            reason: "the heading allows no action of the scenario".to_owned(),
        })
    }
}
