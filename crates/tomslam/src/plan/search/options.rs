//! The planner's options: the lattice constants and the default margin, the search mode,
//! [`PlanOptions`] and their validation, and [`PlanError`].

use crate::plan::predict::PriorMap;
use crate::scenario::Scenario;
use serde::Serialize;

/// Quantum of the distance lattice (m): each action's `Δd` is rounded to a whole number of
/// quanta to key the decision nodes, so that sums in different orders meet at the same node.
pub const D_QUANTUM_M: f64 = 1e-6;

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

/// Options of [`plan`].
///
/// [`plan`]: super::plan
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanOptions {
    /// Safety margin: every decision step must satisfy `p ≤ δ − margin` (units of the
    /// metric). Default 0.
    pub margin: f64,
    /// Which beacons the prediction may assume. Default [`PriorMap::Mapped`] (conservative).
    pub prior_map: PriorMap,
    /// Deterministic budget: labels expanded before the search stops with
    /// [`PlanOutcome::Budget`] (never wall-clock). Default 1500 (under a second from the
    /// corridor start on two cores).
    ///
    /// [`PlanOutcome::Budget`]: super::PlanOutcome::Budget
    pub max_expansions: usize,
    /// Rollouts the speed-mix heuristic may spend on the incumbent. Default 48.
    pub incumbent_rollouts: usize,
    /// Budget of the receding-horizon [`super::Planner`] when it has a warm start (the previous
    /// plan's remaining actions, usually still near-optimal): labels expanded before it keeps
    /// the best plan found. Default 300.
    ///
    /// [`super::Planner`]: crate::plan::Planner
    pub replan_expansions: usize,
    /// Search strategy. Default [`SearchMode::Exact`].
    pub mode: SearchMode,
    /// The receding-horizon [`super::Planner`] gives up, and the run ends without reaching,
    /// after this many decisions in a row without a plan ([`ControlError::GaveUp`]); 0 never
    /// gives up. Its fallback (the action with the smallest predicted next `p`) lowers `p`
    /// but makes no progress, so where the search can find nothing a run would otherwise
    /// take a failed search at every decision up to the time limit. Default 10.
    ///
    /// [`super::Planner`]: crate::plan::Planner
    /// [`ControlError::GaveUp`]: crate::control::ControlError::GaveUp
    pub max_fallback_streak: usize,
    /// The receding-horizon [`super::Planner`] stops the run, which then ends without
    /// reaching, when it would rotate on the spot more than this many times in a row
    /// ([`ControlError::Stalled`]); 0 never stops. Where the filter gets less from a rotation
    /// than the prediction expects, every new plan can start with another rotation, and the
    /// robot turns on the spot up to the time limit (on `paper` with a viewpoint gate, 157–159
    /// rotations at one place). Default 20: ten turns back and forth at one place.
    ///
    /// [`super::Planner`]: crate::plan::Planner
    /// [`ControlError::Stalled`]: crate::control::ControlError::Stalled
    pub max_rotation_streak: usize,
}

impl Default for PlanOptions {
    fn default() -> Self {
        Self {
            margin: 0.0,
            prior_map: PriorMap::Mapped,
            max_expansions: 1500,
            incumbent_rollouts: 48,
            replan_expansions: 300,
            mode: SearchMode::Exact,
            max_fallback_streak: 10,
            max_rotation_streak: 20,
        }
    }
}

/// An error of the planner's input.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// An option has a value the planner cannot accept.
    #[error("planner option `{field}` = {value}: {reason}")]
    InvalidOption {
        /// The option.
        field: String,
        /// Its value.
        value: String,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// The filter failed while building the start state.
    #[error("the filter failed while building the planning state: {0}")]
    Filter(#[from] crate::ekf::EkfError),
}

impl PlanOptions {
    /// Checks the options against the scenario: `0 ≤ margin < δ`, a budget of at least one
    /// expansion, a beam of width at least one.
    pub fn validate(&self, scenario: &Scenario) -> Result<(), PlanError> {
        let bad = |field: &str, value: String, reason: String| PlanError::InvalidOption {
            field: field.to_owned(),
            value,
            reason,
        };
        let delta = scenario.task.delta;
        if !(self.margin.is_finite() && self.margin >= 0.0 && self.margin < delta) {
            return Err(bad(
                "margin",
                self.margin.to_string(),
                format!("must be a number in [0, δ) with δ = {delta}"),
            ));
        }
        if self.max_expansions == 0 {
            return Err(bad(
                "max_expansions",
                "0".to_owned(),
                "the search needs a budget of at least one expansion".to_owned(),
            ));
        }
        if let SearchMode::Beam { width: 0 } = self.mode {
            return Err(bad(
                "mode.width",
                "0".to_owned(),
                "a beam keeps at least one label".to_owned(),
            ));
        }
        if let SearchMode::Sampled { particles } = self.mode
            && !(1..=crate::plan::sampled::MAX_PARTICLES).contains(&particles)
        {
            return Err(bad(
                "mode.particles",
                particles.to_string(),
                format!(
                    "give 1 to {} sampled futures",
                    crate::plan::sampled::MAX_PARTICLES
                ),
            ));
        }
        Ok(())
    }
}
