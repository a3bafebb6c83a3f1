//! The DP control law in closed loop with its recovery, and two laws for two regimes of the
//! error growth.

use super::{ControlError, Controller, DecisionContext, LegStart, Predictor, find_action};
use crate::action::{Action, Heading, Motion};

/// The DP control law `u*(p, d)` of Section III-C run in closed loop (Section IV-C): at each
/// decision step it looks up the law at the filter's `p_k`, the distance `d_k` and the heading.
///
/// The law is computed on an error-growth model; in SLAM, `p_k` can leave the region where the
/// law has an admissible action (for example `p_k > δ` after the model under-predicted a
/// step, so that the model says no action sequence keeps `p ≤ δ` to the end). There the
/// controller falls back to recovery — getting back into the law's domain by lowering `p` —
/// and marks the step [`RECOVERY`] ([`Controller::decided_by`]): facing the destination it rotates;
/// facing the start it rotates back once the law has an action facing the destination again
/// (or the robot is back at the start), and otherwise takes the backward action with the
/// smallest predicted next `p`.
#[derive(Clone)]
pub struct LawController {
    law: std::sync::Arc<crate::dp::law::ControlLaw>,
    /// Scenario action index for each of the law's actions.
    to_scenario: Vec<usize>,
    recover: Predictor,
    /// Whether the last step was taken by recovery.
    recovered: bool,
    label: String,
}

/// The note of a step a DP law's controller took by recovery ([`Controller::decided_by`]).
pub const RECOVERY: &str = "recovery";

impl LawController {
    /// A controller running `law`, whose action names must all exist in `actions`;
    /// `predict` (on scenario action indices) ranks backward actions during recovery. Clones
    /// share the law.
    pub fn new(
        law: std::sync::Arc<crate::dp::law::ControlLaw>,
        actions: &[Action],
        predict: Predictor,
        label: &str,
    ) -> Result<Self, ControlError> {
        let to_scenario = law
            .action_names()
            .iter()
            .map(|n| find_action(actions, n))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            law,
            to_scenario,
            recover: predict,
            recovered: false,
            label: label.to_owned(),
        })
    }
}

impl LawController {
    /// Whether the law has an action the heading allows at `ctx`'s `(p, d)`: whether
    /// [`Controller::choose`] would follow the law rather than recover.
    pub fn has_action(&self, ctx: &DecisionContext<'_>) -> bool {
        self.law
            .action(ctx.heading, ctx.p, ctx.d_m)
            .is_some_and(|a| ctx.actions[self.to_scenario[a]].allowed(ctx.heading))
    }
}

impl Controller for LawController {
    fn name(&self) -> String {
        self.label.clone()
    }

    fn decided_by(&self) -> Option<&str> {
        self.recovered.then_some(RECOVERY)
    }

    fn choose(&mut self, ctx: &DecisionContext<'_>) -> Result<usize, ControlError> {
        self.recovered = false;
        if let Some(a) = self.law.action(ctx.heading, ctx.p, ctx.d_m) {
            let i = self.to_scenario[a];
            if ctx.actions[i].allowed(ctx.heading) {
                return Ok(i);
            }
        }
        self.recovered = true;
        let rotation = ctx.allowed().find(|&i| ctx.actions[i].is_rotation());
        // Facing the start, turn around as soon as the law has a way forward again (or the
        // robot is back at the start); otherwise back up to lower p.
        let resume = ctx.heading == Heading::TowardStart
            && (self
                .law
                .action(Heading::TowardGoal, ctx.p, ctx.d_m)
                .is_some()
                || ctx.d_m >= self.law.d_nodes().last().copied().unwrap_or(f64::INFINITY));
        let pick = match ctx.heading {
            Heading::TowardGoal => rotation,
            Heading::TowardStart if resume => rotation,
            Heading::TowardStart => ctx
                .allowed()
                .filter(|&i| matches!(ctx.actions[i].motion, Motion::Backward { .. }))
                .min_by(|&a, &b| (self.recover)(a, ctx.p).total_cmp(&(self.recover)(b, ctx.p))),
        };
        pick.ok_or_else(|| ControlError::NoAdmissibleAction {
            p: ctx.p,
            d_m: ctx.d_m,
            heading: ctx.heading,
            reason: "the law has no action here and no recovery action exists".to_owned(),
        })
    }
}

/// Two DP laws for two regimes of the error growth, chosen online (the paper's Section V:
/// several models, the matching one's law applied): one solved on a model fitted to transitions
/// that drove onto **new ground** (forward past the furthest point reached so far), one on a
/// model fitted to **revisits** (everything else: forward over corridor already driven,
/// backward, rotations).
///
/// # Design
/// The regime is a fact of the state that the p-only model cannot see — how far the robot has
/// been — so the controller tracks the furthest point reached, `d_min` (the smallest distance
/// to the destination seen at a decision step). At each step it asks the revisit law first; if
/// that law's action is a forward drive that would end beyond `d_min`, or it has no action
/// while the robot faces the destination at the frontier, the step is new ground and the
/// new-ground law decides instead — if it has an action there; otherwise the revisit law
/// does. Each law is optimal for a model that assumes its regime forever (the new-ground law
/// that every advance is a first pass, so re-advancing after a retreat grows `p` as fast as
/// the first time; the revisit law that no advance is), so the new-ground law may have no
/// value far from the destination, and the switch is a heuristic combination, not an optimum
/// of a model with `d_min` in its state (that would add a third dimension to the DP); its
/// value is measured in the closed loop. Where the deciding law has no action, the revisit
/// law's [`LawController`] recovery acts. The steps the new-ground law decides are marked
/// [`NEW_GROUND`], those taken by recovery [`RECOVERY`] ([`Controller::decided_by`]).
#[derive(Clone)]
pub struct RegimeLawController {
    new_ground: LawController,
    revisit: LawController,
    d_min_m: f64,
    /// The note of the last step.
    last: Option<&'static str>,
}

/// The note of a step the new-ground law of a [`RegimeLawController`] decided.
pub const NEW_GROUND: &str = "new ground";

impl RegimeLawController {
    /// The two laws (see [`LawController::new`] for the checks and the recovery).
    pub fn new(new_ground: LawController, revisit: LawController) -> Self {
        Self {
            new_ground,
            revisit,
            d_min_m: f64::INFINITY,
            last: None,
        }
    }

    /// Whether the step is on new ground (type docs).
    fn on_new_ground(&self, ctx: &DecisionContext<'_>) -> bool {
        if ctx.heading != Heading::TowardGoal {
            return false;
        }
        match self.revisit.law.action(ctx.heading, ctx.p, ctx.d_m) {
            Some(a) => {
                let action = &ctx.actions[self.revisit.to_scenario[a]];
                matches!(action.motion, Motion::Forward { .. })
                    && ctx.d_m + action.delta_d_m() < self.d_min_m - 1e-9
            }
            None => ctx.d_m <= self.d_min_m + 1e-9,
        }
    }
}

impl Controller for RegimeLawController {
    fn name(&self) -> String {
        format!("{} / {}", self.new_ground.name(), self.revisit.name())
    }

    fn decided_by(&self) -> Option<&str> {
        self.last
    }

    fn choose(&mut self, ctx: &DecisionContext<'_>) -> Result<usize, ControlError> {
        self.d_min_m = self.d_min_m.min(ctx.d_m);
        let (law, note) = if self.on_new_ground(ctx) && self.new_ground.has_action(ctx) {
            (&mut self.new_ground, Some(NEW_GROUND))
        } else {
            (&mut self.revisit, None)
        };
        let chosen = law.choose(ctx);
        self.last = if law.recovered { Some(RECOVERY) } else { note };
        chosen
    }

    fn reset(&mut self) {
        self.d_min_m = f64::INFINITY;
        self.last = None;
    }

    /// Everything ahead on a new leg is new ground for it.
    fn start_leg(&mut self, _leg: &LegStart) {
        self.d_min_m = f64::INFINITY;
    }
}
