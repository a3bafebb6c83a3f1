//! Controllers: the rule that picks the next action at each decision step (Section II-C).
//!
//! The closed-loop runner ([`crate::mission`]) asks a [`Controller`] for an action whenever the
//! previous one has finished, handing it a [`DecisionContext`] with the error bound `p_k`, the
//! distance `d_k`, the heading, the time and read access to the filter. The controller answers
//! with the index of an action in the scenario's action set; the runner rejects an action that
//! the heading does not allow (eqs. 22–23) rather than silently replacing it.

use crate::action::{Action, Heading, Motion};
use crate::ekf::EkfSlam;
use crate::ekf::gate::FusionGate;
use serde::Serialize;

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

/// Largest repeat count of one script item (`fwd15*N`): a script is stored as items and counts,
/// never expanded, so the limit only keeps counts meaningful (1e6 actions of 15 s are 174
/// days).
pub const MAX_SCRIPT_REPEAT: u64 = 1_000_000;

/// A fixed sequence of actions, ignoring the state. Parsed from a spec like
/// `fwd15*8,rotate,back15*4` (name, optionally `*count` with `1 ≤ count ≤`
/// [`MAX_SCRIPT_REPEAT`]); kept as `(action, count)` items, so a long script costs no memory.
#[derive(Clone, Debug)]
pub struct Script {
    spec: String,
    items: Vec<(usize, u64)>,
    /// Next item and how many of its repeats are already taken.
    cursor: (usize, u64),
}

impl Script {
    /// Parses a script spec against an action set.
    pub fn parse(spec: &str, actions: &[Action]) -> Result<Self, ControlError> {
        let bad = |item: &str, reason: &str| ControlError::BadScript {
            item: item.to_owned(),
            reason: reason.to_owned(),
        };
        let mut items = Vec::new();
        for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (name, count) = match item.split_once('*') {
                Some((n, c)) => {
                    let count = c.trim().parse::<u64>().map_err(|_| {
                        bad(
                            item,
                            "the repeat count must be a whole number, e.g. fwd15*8",
                        )
                    })?;
                    if count == 0 || count > MAX_SCRIPT_REPEAT {
                        return Err(bad(
                            item,
                            &format!("the repeat count must be between 1 and {MAX_SCRIPT_REPEAT}"),
                        ));
                    }
                    (n.trim(), count)
                }
                None => (item, 1),
            };
            items.push((find_action(actions, name)?, count));
        }
        if items.is_empty() {
            return Err(bad(
                spec,
                "the script names no action; give e.g. script:fwd15*8,rotate,back15*4",
            ));
        }
        Ok(Self {
            spec: spec.to_owned(),
            items,
            cursor: (0, 0),
        })
    }

    /// A script of the given scenario action indices, one each, named `label`.
    pub fn from_indices(label: &str, indices: &[usize]) -> Self {
        Self {
            spec: label.to_owned(),
            items: indices.iter().map(|&i| (i, 1)).collect(),
            cursor: (0, 0),
        }
    }

    /// Number of actions the script holds.
    pub fn len(&self) -> u64 {
        self.items.iter().map(|&(_, n)| n).sum()
    }

    /// Whether the script holds no action (never true for a parsed script).
    pub fn is_empty(&self) -> bool {
        self.items.is_empty()
    }
}

impl Controller for Script {
    fn name(&self) -> String {
        format!("script:{}", self.spec)
    }

    fn choose(&mut self, _ctx: &DecisionContext<'_>) -> Result<usize, ControlError> {
        let (item, taken) = self.cursor;
        let &(index, count) = self
            .items
            .get(item)
            .ok_or(ControlError::ScriptExhausted { steps: self.len() })?;
        self.cursor = if taken + 1 < count {
            (item, taken + 1)
        } else {
            (item + 1, 0)
        };
        Ok(index)
    }

    fn reset(&mut self) {
        self.cursor = (0, 0);
    }
}

/// A setting of the [`Hysteresis`] heuristic: drive at `speed_m_per_s`, turn back once
/// `p > upper`, forward again once `p ≤ lower`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HysteresisSetting {
    /// Driving speed (m/s).
    pub speed_m_per_s: f64,
    /// Turn back once `p > upper`.
    pub upper: f64,
    /// Turn forward again once `p ≤ lower`.
    pub lower: f64,
}

/// The paper's heuristic (Section IV-C): 15 cm/s, rotate back above 0.015, forward again at
/// 0.009.
pub const PAPER_HEURISTIC: HysteresisSetting = HysteresisSetting {
    speed_m_per_s: 0.15,
    upper: 0.015,
    lower: 0.009,
};

impl std::fmt::Display for HysteresisSetting {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // Rounded to 1e-9 cm/s so that 0.15 m/s prints as 15, not 15.000000000000002.
        let cm_per_s = (self.speed_m_per_s * 1e11).round() / 1e9;
        write!(
            f,
            "{cm_per_s} cm/s, rotate back above {}, forward again at {}",
            self.upper, self.lower
        )
    }
}

/// The paper's heuristic (Section IV-C): drive at one fixed speed; facing the destination,
/// rotate once `p` exceeds `upper`; facing the start, drive back until `p` has fallen to
/// `lower`, then rotate and drive forward again. The paper's setting is [`PAPER_HEURISTIC`].
///
/// The thresholds are checked at decision steps, so `p` can pass `upper` by up to one step's
/// growth before the robot turns — the paper's heuristic has the same property.
#[derive(Clone, Debug, Serialize)]
pub struct Hysteresis {
    /// Forward action used while advancing.
    pub forward: usize,
    /// Backward action used while retreating.
    pub backward: usize,
    /// The rotation.
    pub rotate: usize,
    /// Turn back once `p > upper`.
    pub upper: f64,
    /// Turn forward again once `p ≤ lower`.
    pub lower: f64,
    /// The driving speed (m/s), for the name.
    pub speed_m_per_s: f64,
}

impl Hysteresis {
    /// The heuristic at `speed_m_per_s`, using the forward and backward actions of that speed
    /// and the first rotation of the action set.
    pub fn new(
        actions: &[Action],
        speed_m_per_s: f64,
        upper: f64,
        lower: f64,
    ) -> Result<Self, ControlError> {
        let pick = |want_forward: bool| {
            actions.iter().position(|a| match a.motion {
                Motion::Forward { speed_m_per_s: s } => {
                    want_forward && (s - speed_m_per_s).abs() < 1e-9
                }
                Motion::Backward { speed_m_per_s: s } => {
                    !want_forward && (s - speed_m_per_s).abs() < 1e-9
                }
                Motion::Rotate { .. } => false,
            })
        };
        let missing = |what: &str| ControlError::UnknownAction {
            name: format!("{what} at {speed_m_per_s} m/s"),
            known: actions
                .iter()
                .map(|a| a.name.as_str())
                .collect::<Vec<_>>()
                .join(", "),
        };
        Ok(Self {
            forward: pick(true).ok_or_else(|| missing("forward"))?,
            backward: pick(false).ok_or_else(|| missing("backward"))?,
            rotate: actions
                .iter()
                .position(Action::is_rotation)
                .ok_or_else(|| missing("rotation"))?,
            upper,
            lower,
            speed_m_per_s,
        })
    }

    /// The paper's setting, [`PAPER_HEURISTIC`].
    pub fn paper(actions: &[Action]) -> Result<Self, ControlError> {
        let h = PAPER_HEURISTIC;
        Self::new(actions, h.speed_m_per_s, h.upper, h.lower)
    }
}

impl Controller for Hysteresis {
    fn name(&self) -> String {
        format!(
            "hysteresis({} cm/s, {}/{})",
            self.speed_m_per_s * 100.0,
            self.upper,
            self.lower
        )
    }

    fn choose(&mut self, ctx: &DecisionContext<'_>) -> Result<usize, ControlError> {
        Ok(match ctx.heading {
            Heading::TowardGoal if ctx.p > self.upper => self.rotate,
            Heading::TowardGoal => self.forward,
            Heading::TowardStart if ctx.p <= self.lower => self.rotate,
            Heading::TowardStart => self.backward,
        })
    }
}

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

/// A *standing start*: turn on the spot `rotations` times before the first drive, then hand
/// every decision to the inner controller (a DP law, say).
///
/// Standing at the start, whose pose is known exactly, a filter that fuses every scan maps
/// the first beacons while it turns (a 36 s rotation at a 0.3 s scan period is 120 scans) far
/// better than one pass does; `p` then grows much more slowly for the rest of the corridor,
/// and the covariance planner finds this manoeuvre on its own. A p-only model cannot: a
/// rotation leaves `p` where it is, so no DP on it plans one. This wrapper adds it in front of
/// such a law, which then acts on the slower growth through its feedback on `p`. Behind a
/// viewpoint gate without its turn rule ([`crate::ekf::gate`], as on `paper`) a turn on the
/// spot fuses only the beacons it brings into view, and the standing start does not pay.
pub struct StandingStart {
    inner: Box<dyn Controller>,
    rotate: usize,
    rotations: usize,
    done: usize,
    /// Whether the last step was the inner controller's.
    inner_decides: bool,
}

impl StandingStart {
    /// Turns `rotations` times with the first rotation of `actions`, then runs `inner`.
    ///
    /// # Errors
    /// [`ControlError::UnknownAction`] when `actions` holds no rotation.
    pub fn new(
        inner: Box<dyn Controller>,
        actions: &[Action],
        rotations: usize,
    ) -> Result<Self, ControlError> {
        Ok(Self::with_rotation(
            inner,
            Self::rotation_of(actions)?,
            rotations,
        ))
    }

    /// Turns `rotations` times with action `rotate` (an index into the scenario's actions,
    /// from [`Self::rotation_of`]), then runs `inner`.
    pub fn with_rotation(inner: Box<dyn Controller>, rotate: usize, rotations: usize) -> Self {
        Self {
            inner,
            rotate,
            rotations,
            done: 0,
            inner_decides: false,
        }
    }

    /// The index of the first rotation of `actions`, the one a standing start turns with.
    ///
    /// # Errors
    /// [`ControlError::UnknownAction`] when `actions` holds no rotation.
    pub fn rotation_of(actions: &[Action]) -> Result<usize, ControlError> {
        actions
            .iter()
            .position(Action::is_rotation)
            .ok_or_else(|| ControlError::UnknownAction {
                name: "a rotation for the standing start".to_owned(),
                known: actions
                    .iter()
                    .map(|a| a.name.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }
}

impl Controller for StandingStart {
    fn name(&self) -> String {
        format!(
            "{}, after {} rotations at the start",
            self.inner.name(),
            self.rotations
        )
    }

    fn choose(&mut self, ctx: &DecisionContext<'_>) -> Result<usize, ControlError> {
        self.inner_decides = self.done == self.rotations;
        if !self.inner_decides {
            self.done += 1;
            return Ok(self.rotate);
        }
        self.inner.choose(ctx)
    }

    /// The inner controller's note, once it decides.
    fn decided_by(&self) -> Option<&str> {
        self.inner_decides
            .then(|| self.inner.decided_by())
            .flatten()
    }

    fn reset(&mut self) {
        self.done = 0;
        self.inner_decides = false;
        self.inner.reset();
    }

    /// The turns are made at the mission's start only.
    fn start_leg(&mut self, leg: &LegStart) {
        self.inner.start_leg(leg);
    }
}
