//! What a search returns: the plan and its predicted steps, how the search ended, its work
//! counters and the report.

use super::PlanOptions;
use crate::action::Heading;
use serde::Serialize;

/// One decision step of a plan, as predicted.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlannedStep {
    /// Decision-step index, counted from the state the plan starts at.
    pub step: usize,
    /// Index of the action taken here in the scenario's action set (`None` on the final
    /// record).
    pub action_index: Option<usize>,
    /// Its name (empty on the final record).
    pub action: String,
    /// Time at the decision step (s, since the mission start).
    pub time_s: f64,
    /// Distance to the destination (m).
    pub d_m: f64,
    /// Which way the robot faces.
    pub heading: Heading,
    /// Predicted error bound `p` at the decision step.
    pub p: f64,
}

/// An action sequence from the planning state to the destination, with its prediction.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Plan {
    /// The actions (indices into the scenario's action set).
    pub actions: Vec<usize>,
    /// One record per decision step plus the final one at the destination.
    pub steps: Vec<PlannedStep>,
    /// Time from the planning state to the destination (s).
    pub duration_s: f64,
    /// Largest predicted `p` over the decision steps after the first.
    pub max_p: f64,
}

/// How a search ended.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum PlanOutcome {
    /// The search exhausted every label that could beat the plan: it is a minimum-time
    /// action sequence over the action lattice for the prediction.
    Optimal {
        /// The plan.
        plan: Plan,
    },
    /// The search exhausted every label without reaching the destination: no action
    /// sequence keeps the predicted `p ≤ δ − margin` at every decision step (within the
    /// mission's time limit and without driving back past the start).
    Infeasible,
    /// The expansion budget ran out first.
    Budget {
        /// The best plan found, if any.
        best: Option<Plan>,
        /// A proved lower bound on the optimal duration (s).
        lower_bound_s: f64,
        /// `best.duration_s − lower_bound_s` (s), if a plan was found.
        gap_s: Option<f64>,
    },
    /// A heuristic (beam) search: the plan is feasible for the prediction but nothing is
    /// proved about its optimality.
    Heuristic {
        /// The plan found, if any.
        plan: Option<Plan>,
        /// The beam width.
        beam_width: usize,
    },
    /// The sampled search ([`SearchMode::Sampled`]): every particle reached within `δ` with
    /// the plan; nothing is proved about other futures or about optimality.
    ///
    /// [`SearchMode::Sampled`]: super::SearchMode::Sampled
    Sampled {
        /// The plan found, if any (its `p` per step is the largest over the particles).
        plan: Option<Plan>,
        /// Sampled futures.
        particles: usize,
        /// The excursion rule whose lockstep run is the plan.
        rule: Option<String>,
        /// `plan.duration_s − lower_bound_s` (s), if a plan was found.
        gap_s: Option<f64>,
    },
}

impl PlanOutcome {
    /// [`PlanOutcome::kind`] of [`PlanOutcome::Sampled`].
    pub const SAMPLED: &'static str = "sampled";

    /// The plan to follow, if the search produced one.
    pub fn plan(&self) -> Option<&Plan> {
        match self {
            PlanOutcome::Optimal { plan } => Some(plan),
            PlanOutcome::Budget { best, .. } => best.as_ref(),
            PlanOutcome::Heuristic { plan, .. } | PlanOutcome::Sampled { plan, .. } => {
                plan.as_ref()
            }
            PlanOutcome::Infeasible => None,
        }
    }

    /// `optimal`, `infeasible`, `budget` or `heuristic`.
    pub fn kind(&self) -> &'static str {
        match self {
            PlanOutcome::Optimal { .. } => "optimal",
            PlanOutcome::Infeasible => "infeasible",
            PlanOutcome::Budget { .. } => "budget",
            PlanOutcome::Heuristic { .. } => "heuristic",
            PlanOutcome::Sampled { .. } => Self::SAMPLED,
        }
    }
}

/// Work counters of a search.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct SearchCounters {
    /// Labels generated: children whose covariance was predicted.
    pub generated: usize,
    /// Labels expanded.
    pub expanded: usize,
    /// New labels discarded because a label at the same node dominated them.
    pub pruned_dominance: usize,
    /// Labels already in the open list removed because a new label dominated them.
    pub removed_dominance: usize,
    /// Children not predicted because `f = t + h ≥` the incumbent.
    pub pruned_bound: usize,
    /// Children whose predicted `p` exceeded `δ − margin` (or whose prediction failed).
    pub pruned_infeasible: usize,
    /// Children not generated because they would drive back past the start or reach the
    /// time limit.
    pub pruned_limits: usize,
    /// Action predictions spent on the incumbent (warm start and speed-mix rollouts).
    pub incumbent_predictions: usize,
}

/// Where the first incumbent came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IncumbentSource {
    /// The warm-start sequence handed in (the previous plan's remaining actions).
    WarmStart,
    /// The speed-mix heuristic.
    SpeedMix,
    /// The predictive turn-back heuristic.
    TurnBack,
    /// No incumbent was found before the search.
    None,
}

/// Everything a search reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlanReport {
    /// How it ended, with the plan.
    pub outcome: PlanOutcome,
    /// A proved lower bound on the optimal duration from the planning state (s): the
    /// optimum itself when [`PlanOutcome::Optimal`]; the root's `h` for heuristic searches.
    pub lower_bound_s: f64,
    /// Duration of the first incumbent (s) and where it came from.
    pub incumbent_s: Option<f64>,
    /// Source of the first incumbent.
    pub incumbent_source: IncumbentSource,
    /// Work counters.
    pub counters: SearchCounters,
    /// The options used (margin, prior map, budget, mode).
    pub options: PlanOptions,
}
