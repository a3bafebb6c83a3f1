//! What a controller is: the decision context it sees, the errors it gives, the
//! [`Controller`] trait and what it is told when a leg starts.

use crate::action::{Action, Heading};
use crate::ekf::EkfSlam;
use crate::ekf::gate::FusionGate;

/// What a controller sees at a decision step.
pub struct DecisionContext<'a> {
    /// Decision-step index `k` (0-based).
    pub step: usize,
    /// Simulated time at the start of the step (s).
    pub time_s: f64,
    /// Error bound `p_k` from the filter.
    pub p: f64,
    /// Distance to the destination `d_k` (m): to the current leg's stop, for a mission with
    /// waypoints ([`crate::scenario::Leg`]).
    pub d_m: f64,
    /// The initial distance `d0` of the current leg (m): the path's length without waypoints.
    pub d0_m: f64,
    /// Index of the current leg (0 without waypoints).
    pub leg: usize,
    /// Which way the robot faces.
    pub heading: Heading,
    /// The bound `δ` of the mission.
    pub delta: f64,
    /// The scenario's action set.
    pub actions: &'a [Action],
    /// The filter, for controllers that look at more than `p_k`.
    pub filter: &'a EkfSlam,
    /// The filter's viewpoint gate ([`crate::ekf::gate`]), for controllers that predict the
    /// filter.
    pub gate: &'a FusionGate,
}

impl DecisionContext<'_> {
    /// Indices of the actions the heading allows.
    pub fn allowed(&self) -> impl Iterator<Item = usize> + '_ {
        self.actions
            .iter()
            .enumerate()
            .filter(|(_, a)| a.allowed(self.heading))
            .map(|(i, _)| i)
    }
}

/// Why a controller gave no action.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// A scripted controller has run out of actions.
    #[error("the action script ended after {steps} actions")]
    ScriptExhausted {
        /// Number of actions the script held.
        steps: u64,
    },
    /// A script spec cannot be used.
    #[error("script item `{item}`: {reason}")]
    BadScript {
        /// The offending item (or the whole spec).
        item: String,
        /// What is wrong and what would be valid.
        reason: String,
    },
    /// No action is admissible in this state.
    #[error("no admissible action at p = {p}, d = {d_m} m, facing {heading}: {reason}")]
    NoAdmissibleAction {
        /// Error bound.
        p: f64,
        /// Distance (m).
        d_m: f64,
        /// Heading.
        heading: Heading,
        /// Why.
        reason: String,
    },
    /// A planning controller found no plan at this many decisions in a row and gave up.
    #[error(
        "no plan at {decisions} decisions in a row (the last at p = {p:.5}, d = {d_m:.2} m): the search finds no way to the destination within its budget and δ"
    )]
    GaveUp {
        /// Consecutive decisions without a plan.
        decisions: usize,
        /// Error bound at the last of them.
        p: f64,
        /// Distance at the last of them (m).
        d_m: f64,
    },
    /// A planning controller would have rotated on the spot more times in a row than its limit.
    #[error(
        "{rotations} rotations in a row on the spot (the last at p = {p:.5}, d = {d_m:.2} m): each new plan starts with another rotation, and the filter does not get from them what the prediction expects"
    )]
    Stalled {
        /// Consecutive rotations already made.
        rotations: usize,
        /// Error bound at the decision that would have rotated again.
        p: f64,
        /// Distance at that decision (m).
        d_m: f64,
    },
    /// The controller was configured with an action name the scenario lacks.
    #[error("unknown action `{name}`; the scenario's actions are: {known}")]
    UnknownAction {
        /// The name given.
        name: String,
        /// Comma-separated names of the scenario's actions.
        known: String,
    },
}

/// A decision rule for the closed loop.
pub trait Controller {
    /// Name used in logs and reports.
    fn name(&self) -> String;
    /// Picks the index of the next action in `ctx.actions`.
    fn choose(&mut self, ctx: &DecisionContext<'_>) -> Result<usize, ControlError>;
    /// What decided the action of the last [`Self::choose`], if not the controller's own rule:
    /// `recovery`, `fallback`, the name of a regime or of a model… The closed loop records it
    /// with the step ([`crate::mission::StepRecord::decided_by`]) and counts it in the run's
    /// summary. By default nothing.
    fn decided_by(&self) -> Option<&str> {
        None
    }
    /// Resets any internal state before a new mission.
    fn reset(&mut self) {}
    /// Called by the closed loop of a mission with waypoints before the first decision of
    /// each leg (the first leg too): a controller that keeps state along the path (a
    /// furthest point, a plan) or predicts along it starts afresh on the leg's own scenario.
    /// Never called for a mission without waypoints. By default nothing.
    fn start_leg(&mut self, leg: &LegStart) {
        let _ = leg;
    }
}

/// What a controller is told when a leg of a mission with waypoints starts
/// ([`Controller::start_leg`]).
#[derive(Clone, Debug)]
pub struct LegStart {
    /// The leg.
    pub leg: crate::scenario::Leg,
    /// How many legs the mission has.
    pub legs: usize,
    /// The scenario of the leg alone ([`crate::scenario::Scenario::leg_scenario`]): the leg's
    /// piece of the path, its `d0` the leg's length, its destination the leg's stop.
    pub scenario: std::sync::Arc<crate::scenario::Scenario>,
}

/// The index of the action called `name`, or the error that lists the actions there are.
pub(crate) fn find_action(actions: &[Action], name: &str) -> Result<usize, ControlError> {
    actions
        .iter()
        .position(|a| a.name == name)
        .ok_or_else(|| ControlError::UnknownAction {
            name: name.to_owned(),
            known: actions
                .iter()
                .map(|a| a.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        })
}
