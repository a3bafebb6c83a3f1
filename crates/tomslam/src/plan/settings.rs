//! What the searches, the rules and the controllers of the planner share: the destination
//! threshold, the default margin and the search mode.

use serde::Serialize;

/// `d ≤ D_REACHED_M` counts as the destination, as in the closed loop.
pub const D_REACHED_M: f64 = 1e-9;

/// The margin below `δ` of the controller spec `planner`, of `tomslam plan` and of the
/// excursion rules when none is given (units of `p`). The closed loop replans from the
/// filter's actual covariance, which drifts from the noise-free prediction; a plan that runs
/// right up to `δ` then has to be repaired with slower actions or a turn back, or passes `δ`.
///
/// Chosen by a rule fixed before measuring, on the training seeds 1–20 of both embedded
/// scenarios, from `{0, 0.0001, …, 0.0005}`: among the margins with which `planner:M` reaches
/// on every seed with no decision step over `δ` on both scenarios and is within 1 % of the
/// best mean time on `corridor`, the one with the smallest mean time on `paper`. Measured
/// (`tomslam sweep` over `planner:M`, mean time to the destination):
///
/// | margin | `paper` | `corridor` |
/// |---|---|---|
/// | 0 | 946.0 s, 1 of 20 runs over `δ` | 248.7 s |
/// | 0.0001 | 981.3 s | 236.4 s |
/// | 0.0002 | 984.5 s | 214.5 s |
/// | 0.0003 | **962.4 s** | 210.0 s on every seed |
/// | 0.0004 | 1030.5 s | 210.0 s on every seed |
/// | 0.0005 | 1023.0 s | 210.0 s on every seed |
///
/// It is also what `tomslam reproduce` measures on `paper` for the excursion rules: the
/// largest excess of the realised `p` over the filter's noise-free one-step prediction,
/// 2.93e-4, rounded up. The guide's planner page gives its evaluation on other seeds.
/// [`PlanOptions::default`] keeps margin 0: the exact minimum-time plan for the prediction.
///
/// [`PlanOptions::default`]: crate::plan::PlanOptions::default
pub const DEFAULT_MARGIN: f64 = 0.0003;

/// Search strategy.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum SearchMode {
    /// Best-first search with provably safe pruning: optimal over the action lattice when it
    /// finishes within the budget (default).
    Exact,
    /// Beam search keeping the `width` best labels (by `f`, then `p`) per depth: a heuristic;
    /// its result is labelled [`PlanOutcome::Heuristic`] and proves nothing.
    ///
    /// [`PlanOutcome::Heuristic`]: super::PlanOutcome::Heuristic
    Beam {
        /// Labels kept per depth.
        width: usize,
    },
    /// The sampled search of [`super::sampled`]: excursion rules run in lockstep on sampled
    /// futures of the SLAM, for the regime where turning back is necessary. Its result is
    /// labelled [`PlanOutcome::Sampled`]: shown on the particles, not proved.
    ///
    /// [`super::sampled`]: crate::plan::sampled
    /// [`PlanOutcome::Sampled`]: super::PlanOutcome::Sampled
    Sampled {
        /// Sampled futures (1 to [`super::sampled::MAX_PARTICLES`]).
        ///
        /// [`super::sampled::MAX_PARTICLES`]: crate::plan::sampled::MAX_PARTICLES
        particles: usize,
    },
}
