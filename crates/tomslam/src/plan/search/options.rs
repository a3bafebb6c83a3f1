//! The planner's options: the quantum of the distance lattice, [`PlanOptions`] and their
//! validation, and [`PlanError`].

use crate::plan::predict::PriorMap;
use crate::plan::settings::SearchMode;
use crate::scenario::Scenario;
use serde::Serialize;

/// Quantum of the distance lattice (m): each action's `Δd` is rounded to a whole number of
/// quanta to key the decision nodes, so that sums in different orders meet at the same node.
pub const D_QUANTUM_M: f64 = 1e-6;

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
