//! Best-first (A*) search over action sequences on the predicted covariance, with Loewner
//! dominance, an incumbent bound and a deterministic expansion budget.

use super::dominance::{canonical_permutation, loewner_le, permuted};
use super::predict::{PlanState, PriorMap, action_ticks, scan_every};
use crate::action::{Heading, Motion};
use crate::ekf::gate::GateThreshold;
use crate::scenario::Scenario;
use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::Serialize;
use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap};
use std::sync::Arc;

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
    Beam {
        /// Labels kept per depth.
        width: usize,
    },
    /// The sampled search of [`super::sampled`]: excursion rules run in lockstep on sampled
    /// futures of the SLAM, for the regime where turning back is necessary. Its result is
    /// labelled [`PlanOutcome::Sampled`]: shown on the particles, not proved.
    Sampled {
        /// Sampled futures (1 to [`super::sampled::MAX_PARTICLES`]).
        particles: usize,
    },
}

/// The plan of `actions` from a state at tick `root_tick`, with `(p, d, heading, tick)` per
/// decision step (`actions.len() + 1` of them, the last at the destination).
pub(super) fn plan_of(
    scenario: &Scenario,
    root_tick: u64,
    actions: &[usize],
    states: &[(f64, f64, Heading, u64)],
) -> Plan {
    let dt = scenario.robot.dt_s;
    let steps: Vec<PlannedStep> = states
        .iter()
        .enumerate()
        .map(|(k, &(p, d_m, heading, tick))| PlannedStep {
            step: k,
            action_index: actions.get(k).copied(),
            action: actions
                .get(k)
                .map(|&a| scenario.actions[a].name.clone())
                .unwrap_or_default(),
            time_s: tick as f64 * dt,
            d_m,
            heading,
            p,
        })
        .collect();
    let last = states.last().map_or(root_tick, |s| s.3);
    Plan {
        actions: actions.to_vec(),
        max_p: steps.iter().skip(1).map(|s| s.p).fold(0.0, f64::max),
        steps,
        duration_s: last.saturating_sub(root_tick) as f64 * dt,
    }
}

/// Options of [`plan`].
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
    pub max_expansions: usize,
    /// Rollouts the speed-mix heuristic may spend on the incumbent. Default 48.
    pub incumbent_rollouts: usize,
    /// Budget of the receding-horizon [`super::Planner`] when it has a warm start (the previous
    /// plan's remaining actions, usually still near-optimal): labels expanded before it keeps
    /// the best plan found. Default 300.
    pub replan_expansions: usize,
    /// Search strategy. Default [`SearchMode::Exact`].
    pub mode: SearchMode,
    /// The receding-horizon [`super::Planner`] gives up, and the run ends without reaching,
    /// after this many decisions in a row without a plan ([`ControlError::GaveUp`]); 0 never
    /// gives up. Its fallback (the action with the smallest predicted next `p`) lowers `p`
    /// but makes no progress, so where the search can find nothing a run would otherwise
    /// take a failed search at every decision up to the time limit. Default 10.
    ///
    /// [`ControlError::GaveUp`]: crate::control::ControlError::GaveUp
    pub max_fallback_streak: usize,
    /// The receding-horizon [`super::Planner`] stops the run, which then ends without
    /// reaching, when it would rotate on the spot more than this many times in a row
    /// ([`ControlError::Stalled`]); 0 never stops. Where the filter gets less from a rotation
    /// than the prediction expects, every new plan can start with another rotation, and the
    /// robot turns on the spot up to the time limit (on `paper` with a viewpoint gate, 157–159
    /// rotations at one place). Default 20: ten turns back and forth at one place.
    ///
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
            && !(1..=super::sampled::MAX_PARTICLES).contains(&particles)
        {
            return Err(bad(
                "mode.particles",
                particles.to_string(),
                format!(
                    "give 1 to {} sampled futures",
                    super::sampled::MAX_PARTICLES
                ),
            ));
        }
        Ok(())
    }
}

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

/// Per-action facts the search needs.
struct ActionInfo {
    ticks: u64,
    doff: i64,
    forward: bool,
    rotation: bool,
}

/// The admissible, consistent lower bound `h` on the remaining time (in ticks): the exact
/// minimum time to cover the remaining distance with forward actions alone, ignoring `p`
/// (a small dynamic program over the distance lattice, memoised), plus the shortest
/// rotation when facing the start. It is at least `d / v_max` and tighter on the lattice.
struct LowerBound {
    root_d_m: f64,
    forward: Vec<(u64, i64)>,
    min_rotation: Option<u64>,
    memo: BTreeMap<i64, u64>,
}

const UNREACHABLE: u64 = u64::MAX / 4;

impl LowerBound {
    fn new(root_d_m: f64, actions: &[ActionInfo]) -> Self {
        Self {
            root_d_m,
            forward: actions
                .iter()
                .filter(|a| a.forward && a.doff < 0)
                .map(|a| (a.ticks, a.doff))
                .collect(),
            min_rotation: actions.iter().filter(|a| a.rotation).map(|a| a.ticks).min(),
            memo: BTreeMap::new(),
        }
    }

    fn d_of(&self, off: i64) -> f64 {
        self.root_d_m + off as f64 * D_QUANTUM_M
    }

    fn goal_ticks(&mut self, off: i64) -> u64 {
        if let Some(&v) = self.memo.get(&off) {
            return v;
        }
        if self.forward.is_empty() {
            return UNREACHABLE;
        }
        let mut stack = vec![off];
        while let Some(&o) = stack.last() {
            if self.memo.contains_key(&o) {
                stack.pop();
                continue;
            }
            if self.d_of(o) <= D_REACHED_M {
                self.memo.insert(o, 0);
                stack.pop();
                continue;
            }
            let mut best = UNREACHABLE;
            let mut missing = false;
            for &(ticks, doff) in &self.forward {
                match self.memo.get(&(o + doff)) {
                    Some(&v) => best = best.min(ticks.saturating_add(v)),
                    None => {
                        stack.push(o + doff);
                        missing = true;
                    }
                }
            }
            if !missing {
                self.memo.insert(o, best);
                stack.pop();
            }
        }
        self.memo[&off]
    }

    fn h(&mut self, off: i64, heading: Heading) -> u64 {
        let g = self.goal_ticks(off);
        match heading {
            Heading::TowardGoal => g,
            Heading::TowardStart => match self.min_rotation {
                Some(r) => g.saturating_add(r),
                None => UNREACHABLE,
            },
        }
    }
}

/// One label of the search: a decision node reached by an action sequence.
struct Label {
    parent: Option<usize>,
    action: Option<usize>,
    off: i64,
    ticks: u64,
    d_m: f64,
    heading: Heading,
    p: f64,
    alive: bool,
    /// Kept while the label is alive, for expansion and dominance tests.
    state: Option<Arc<PlanState>>,
    /// The covariance in canonical beacon order, when the state order differs from it.
    canonical: Option<DMatrix<f64>>,
}

impl Label {
    fn covariance(&self) -> Option<&DMatrix<f64>> {
        self.canonical
            .as_ref()
            .or_else(|| self.state.as_ref().map(|s| s.filter.covariance()))
    }
}

/// Dominance key: decision node (distance offset, heading, tick phase, the viewpoint gate's
/// [`FusionGate::key`]) and mapped set.
type NodeKey = (i64, usize, u64, Vec<u64>, Vec<usize>);

/// Shared, read-only context of one search.
struct Ctx<'a> {
    scenario: &'a Scenario,
    root: &'a PlanState,
    prior: PriorMap,
    limit: f64,
    info: Vec<ActionInfo>,
    every: u64,
    gate: GateThreshold,
    time_limit_ticks: u64,
}

impl Ctx<'_> {
    fn feasible(&self, s: &PlanState) -> bool {
        let p = s.p(self.scenario);
        p.is_finite() && p <= self.limit
    }

    fn reached(&self, s: &PlanState) -> bool {
        s.d_m <= D_REACHED_M
    }

    /// Whether `action` may follow at a node with distance `d_m` at absolute tick `tick`: not
    /// past the start, not into the time limit (the heading is checked by the caller).
    fn within_limits(&self, action: usize, d_m: f64, tick: u64) -> bool {
        let a = &self.scenario.actions[action];
        let d_next = d_m + a.delta_d_m();
        let t_next = tick + self.info[action].ticks;
        let reaches = d_next <= D_REACHED_M;
        d_next <= self.scenario.d0_m() + 1e-9 && (reaches || t_next < self.time_limit_ticks)
    }

    fn build_plan(&self, actions: &[usize], states: &[(f64, f64, Heading, u64)]) -> Plan {
        plan_of(self.scenario, self.root.tick, actions, states)
    }

    /// Predicts `actions` from the root; the plan if every step stays feasible and the last
    /// reaches the destination. `cache` shares prefixes between calls.
    fn rollout(
        &self,
        actions: &[usize],
        cache: &mut BTreeMap<Vec<usize>, Arc<PlanState>>,
        predictions: &mut usize,
    ) -> Option<Plan> {
        let mut state = Arc::new(self.root.clone());
        let mut record = vec![(state.p(self.scenario), state.d_m, state.heading, state.tick)];
        for (k, &a) in actions.iter().enumerate() {
            let key = &actions[..=k];
            if !self.scenario.actions[a].allowed(state.heading)
                || !self.within_limits(a, state.d_m, state.tick)
                || self.reached(&state)
            {
                return None;
            }
            let next = match cache.get(key) {
                Some(s) => s.clone(),
                None => {
                    *predictions += 1;
                    let s = Arc::new(state.after(self.scenario, a, self.prior).ok()?);
                    cache.insert(key.to_vec(), s.clone());
                    s
                }
            };
            if !self.feasible(&next) {
                return None;
            }
            record.push((next.p(self.scenario), next.d_m, next.heading, next.tick));
            state = next;
        }
        self.reached(&state)
            .then(|| self.build_plan(actions, &record))
    }
}

/// The predictive turn-back heuristic, for an incumbent when no forward-only mix is feasible:
/// for each forward action, each backward action, a few turn levels and a few return levels
/// (fractions of `δ − margin`), drive forward while the next predicted step stays
/// within the turn level, otherwise rotate, back up until the predicted `p` is below the
/// return level (or the start is reached), rotate and go on. A turn level under the limit
/// leaves room for the rotation, which raises `p` too. The fastest plan that reaches the
/// destination is returned; a setting stops after `max_actions` actions, or when it turns
/// back no nearer the destination than the time before.
fn turn_back(ctx: &Ctx<'_>, max_actions: usize, predictions: &mut usize) -> Option<Plan> {
    let scenario = ctx.scenario;
    let n = scenario.actions.len();
    let rotation = (0..n)
        .filter(|&i| ctx.info[i].rotation)
        .min_by_key(|&i| (ctx.info[i].ticks, i))?;
    let backward: Vec<usize> = (0..n)
        .filter(|&b| matches!(scenario.actions[b].motion, Motion::Backward { .. }))
        .collect();
    let mut settings = Vec::new();
    for f in (0..n).filter(|&i| ctx.info[i].forward) {
        for upper in [1.0, 0.9] {
            for &back in &backward {
                for level in [0.3, 0.5, 0.7] {
                    settings.push((f, back, rotation, upper * ctx.limit, level * ctx.limit));
                }
            }
        }
    }
    // Independent rollouts, in parallel; the fastest wins, the first setting on a tie.
    let results: Vec<(Option<Plan>, usize)> = settings
        .into_par_iter()
        .map(|moves| {
            let mut count = 0;
            let plan = turn_back_rollout(ctx, moves, max_actions, &mut count);
            (plan, count)
        })
        .collect();
    let mut best: Option<Plan> = None;
    for (plan, count) in results {
        *predictions += count;
        if let Some(p) = plan
            && best.as_ref().is_none_or(|b| p.duration_s < b.duration_s)
        {
            best = Some(p);
        }
    }
    best
}

/// One setting of [`turn_back`]: `(forward, backward, rotation, turn level, return level)`.
fn turn_back_rollout(
    ctx: &Ctx<'_>,
    (fwd, back, rotation, upper, lower): (usize, usize, usize, f64, f64),
    max_actions: usize,
    predictions: &mut usize,
) -> Option<Plan> {
    let scenario = ctx.scenario;
    let mut state = ctx.root.clone();
    let mut actions = Vec::new();
    let mut record = vec![(state.p(scenario), state.d_m, state.heading, state.tick)];
    let mut last_turn_d: Option<f64> = None;
    while !ctx.reached(&state) {
        if actions.len() >= max_actions {
            return None;
        }
        let try_step = |a: usize, s: &PlanState, predictions: &mut usize| {
            if !ctx.within_limits(a, s.d_m, s.tick) {
                return None;
            }
            *predictions += 1;
            s.after(scenario, a, ctx.prior)
                .ok()
                .filter(|n| ctx.feasible(n))
        };
        // Two rotations in a row would only spin in place.
        let just_rotated = actions.last() == Some(&rotation);
        let next = match state.heading {
            Heading::TowardGoal => match try_step(fwd, &state, predictions) {
                Some(n) if n.p(scenario) <= upper || just_rotated || ctx.reached(&n) => {
                    Some((fwd, n))
                }
                _ if just_rotated => None,
                _ => try_step(rotation, &state, predictions).map(|n| (rotation, n)),
            },
            Heading::TowardStart => {
                let at_start = !ctx.within_limits(back, state.d_m, state.tick);
                if (state.p(scenario) <= lower && !just_rotated) || at_start {
                    try_step(rotation, &state, predictions).map(|n| (rotation, n))
                } else {
                    try_step(back, &state, predictions).map(|n| (back, n))
                }
            }
        };
        let (a, n) = next?;
        // A turn back no nearer the destination than the last one: the cycle makes no
        // progress, and the setting would only spin until `max_actions`.
        if a == rotation && state.heading == Heading::TowardGoal {
            if last_turn_d.is_some_and(|d| state.d_m >= d - 1e-9) {
                return None;
            }
            last_turn_d = Some(state.d_m);
        }
        actions.push(a);
        record.push((n.p(scenario), n.d_m, n.heading, n.tick));
        state = n;
    }
    Some(ctx.build_plan(&actions, &record))
}

/// The speed-mix heuristic for the first incumbent: the multisets of forward actions that
/// just cover the remaining distance (after one rotation if facing the start), in order of
/// total time and, within one time, slowest mix first (smallest `Σ Δd²`), each driven
/// slowest action first; the first whose prediction stays feasible is the incumbent. At most
/// three mixes per total time and `budget` rollouts in all; mixes not faster than
/// `better_than` ticks are skipped.
fn speed_mix(
    ctx: &Ctx<'_>,
    budget: usize,
    better_than: u64,
    predictions: &mut usize,
) -> Option<Plan> {
    let scenario = ctx.scenario;
    let mut prefix = Vec::new();
    let mut d = ctx.root.d_m;
    let mut t = 0u64;
    if ctx.root.heading == Heading::TowardStart {
        let r = (0..scenario.actions.len())
            .filter(|&i| ctx.info[i].rotation)
            .min_by_key(|&i| (ctx.info[i].ticks, i))?;
        prefix.push(r);
        t += ctx.info[r].ticks;
    }
    // Forward actions, slowest (smallest Δd) first.
    let mut fwd: Vec<(usize, f64)> = (0..scenario.actions.len())
        .filter(|&i| ctx.info[i].forward)
        .map(|i| (i, -scenario.actions[i].delta_d_m()))
        .filter(|&(_, step)| step > 0.0)
        .collect();
    fwd.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
    if fwd.is_empty() || d <= D_REACHED_M {
        return None;
    }
    d = d.max(0.0);
    let mixes = forward_mixes(ctx, d, t, &fwd);
    let mut cache = BTreeMap::new();
    let mut used = 0;
    let mut per_class = 0;
    let mut class = None;
    for (ticks, _, c) in mixes {
        if ticks >= better_than || used >= budget {
            break;
        }
        if class != Some(ticks) {
            class = Some(ticks);
            per_class = 0;
        }
        if per_class >= 3 {
            continue;
        }
        per_class += 1;
        used += 1;
        let mut seq = prefix.clone();
        for (&n, f) in c.iter().zip(&fwd) {
            seq.extend(std::iter::repeat_n(f.0, n));
        }
        if let Some(p) = ctx.rollout(&seq, &mut cache, predictions) {
            return Some(p);
        }
    }
    None
}

/// The minimal mixes of forward actions (`fwd`: index and step, slowest first) covering `d`:
/// `(ticks from t, Σ Δd², counts)`, by total time, then slowest mix first.
fn forward_mixes(
    ctx: &Ctx<'_>,
    d: f64,
    t: u64,
    fwd: &[(usize, f64)],
) -> Vec<(u64, f64, Vec<usize>)> {
    // Enumerate count vectors; the last (largest) action takes the minimal count that covers
    // what is left.
    const MAX_MIXES: usize = 200_000;
    let mut mixes: Vec<(u64, f64, Vec<usize>)> = Vec::new();
    let mut counts = vec![0usize; fwd.len()];
    fn rec(
        i: usize,
        left: f64,
        fwd: &[(usize, f64)],
        counts: &mut Vec<usize>,
        out: &mut Vec<Vec<usize>>,
    ) {
        if out.len() >= MAX_MIXES {
            return;
        }
        let step = fwd[i].1;
        if i + 1 == fwd.len() {
            counts[i] = if left <= D_REACHED_M {
                0
            } else {
                ((left - D_REACHED_M) / step).ceil().max(0.0) as usize
            };
            out.push(counts.clone());
            return;
        }
        let max = ((left.max(0.0)) / step).ceil() as usize;
        for c in 0..=max {
            counts[i] = c;
            rec(i + 1, left - c as f64 * step, fwd, counts, out);
        }
        counts[i] = 0;
    }
    let mut raw = Vec::new();
    rec(0, d, fwd, &mut counts, &mut raw);
    for c in raw {
        let total: f64 = c.iter().zip(fwd).map(|(&n, f)| n as f64 * f.1).sum();
        if total < d - D_REACHED_M {
            continue;
        }
        // Minimal: dropping one of the smallest used steps no longer covers d.
        let smallest = c
            .iter()
            .zip(fwd)
            .filter(|(n, _)| **n > 0)
            .map(|(_, f)| f.1)
            .fold(f64::INFINITY, f64::min);
        if total - smallest >= d - D_REACHED_M {
            continue;
        }
        let ticks: u64 = t + c
            .iter()
            .zip(fwd)
            .map(|(&n, f)| n as u64 * ctx.info[f.0].ticks)
            .sum::<u64>();
        let slowness: f64 = c.iter().zip(fwd).map(|(&n, f)| n as f64 * f.1 * f.1).sum();
        mixes.push((ticks, slowness, c));
    }
    mixes.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
    mixes
}

/// Plans a minimum-time action sequence from `root` to the destination with the predicted
/// `p ≤ δ − margin` at every decision step (see the module doc for the method and its
/// guarantees). `warm` is an optional action sequence (e.g. the previous plan's remaining
/// actions) re-predicted as the first incumbent.
///
/// Deterministic: the same inputs give the same report for any rayon thread count (children
/// are predicted in parallel and merged in action order).
pub fn plan(
    scenario: &Scenario,
    root: &PlanState,
    options: &PlanOptions,
    warm: Option<&[usize]>,
) -> Result<PlanReport, PlanError> {
    options.validate(scenario)?;
    let dt = scenario.robot.dt_s;
    let ctx = context(scenario, root, options);
    let mut counters = SearchCounters::default();
    let mut bound = LowerBound::new(root.d_m, &ctx.info);
    let root_h = bound.h(0, root.heading);
    // The trivial case: already there.
    if ctx.reached(root) {
        let plan = ctx.build_plan(
            &[],
            &[(root.p(scenario), root.d_m, root.heading, root.tick)],
        );
        return Ok(PlanReport {
            outcome: PlanOutcome::Optimal { plan },
            lower_bound_s: 0.0,
            incumbent_s: Some(0.0),
            incumbent_source: IncumbentSource::None,
            counters,
            options: options.clone(),
        });
    }
    let (best, source) = match options.mode {
        // The sampled search judges plans on its particles, not on the prediction.
        SearchMode::Sampled { .. } => (None, IncumbentSource::None),
        _ => first_incumbent(&ctx, options, warm, &mut counters),
    };
    let incumbent_s = best.as_ref().map(|p| p.duration_s);
    let (outcome, lower) = match options.mode {
        SearchMode::Exact => exact(&ctx, options, &mut bound, &mut counters, best),
        SearchMode::Sampled { particles } => {
            return Ok(super::sampled::plan_sampled(
                scenario,
                root,
                options,
                particles,
                root_h as f64 * dt,
            ));
        }
        SearchMode::Beam { width } => {
            let plan = beam(&ctx, options, width, &mut bound, &mut counters, best);
            (
                PlanOutcome::Heuristic {
                    plan,
                    beam_width: width,
                },
                root_h,
            )
        }
    };
    Ok(PlanReport {
        outcome,
        lower_bound_s: lower as f64 * dt,
        incumbent_s,
        incumbent_source: source,
        counters,
        options: options.clone(),
    })
}

/// The search context: per-action lattice steps and the limits.
fn context<'a>(scenario: &'a Scenario, root: &'a PlanState, options: &PlanOptions) -> Ctx<'a> {
    let dt = scenario.robot.dt_s;
    let info: Vec<ActionInfo> = (0..scenario.actions.len())
        .map(|i| {
            let a = &scenario.actions[i];
            ActionInfo {
                ticks: action_ticks(scenario, i),
                doff: (a.delta_d_m() / D_QUANTUM_M).round() as i64,
                forward: matches!(a.motion, Motion::Forward { .. }),
                rotation: a.is_rotation(),
            }
        })
        .collect();
    Ctx {
        scenario,
        root,
        prior: options.prior_map,
        limit: scenario.task.delta - options.margin,
        info,
        every: scan_every(scenario),
        gate: GateThreshold::of(&scenario.filter),
        time_limit_ticks: (scenario.task.time_limit_s / dt).ceil() as u64,
    }
}

/// The first incumbent: the warm start, then the speed-mix heuristic if it can do better.
fn first_incumbent(
    ctx: &Ctx<'_>,
    options: &PlanOptions,
    warm: Option<&[usize]>,
    counters: &mut SearchCounters,
) -> (Option<Plan>, IncumbentSource) {
    let dt = ctx.scenario.robot.dt_s;
    let mut best: Option<Plan> = None;
    let mut source = IncumbentSource::None;
    if let Some(w) = warm.filter(|w| !w.is_empty()) {
        let mut cache = BTreeMap::new();
        if let Some(p) = ctx.rollout(w, &mut cache, &mut counters.incumbent_predictions) {
            best = Some(p);
            source = IncumbentSource::WarmStart;
        }
    }
    let ticks_of = |p: &Plan| (p.duration_s / dt).round() as u64;
    let better_than = best.as_ref().map_or(u64::MAX, ticks_of);
    if options.incumbent_rollouts > 0
        && let Some(p) = speed_mix(
            ctx,
            options.incumbent_rollouts,
            better_than,
            &mut counters.incumbent_predictions,
        )
    {
        best = Some(p);
        source = IncumbentSource::SpeedMix;
    }
    if best.is_none()
        && options.incumbent_rollouts > 0
        && let Some(p) = turn_back(ctx, 400, &mut counters.incumbent_predictions)
    {
        best = Some(p);
        source = IncumbentSource::TurnBack;
    }
    (best, source)
}

/// Candidate children of a label that survive the limits and the bound, in action order.
#[allow(clippy::too_many_arguments)]
fn candidates(
    ctx: &Ctx<'_>,
    bound: &mut LowerBound,
    counters: &mut SearchCounters,
    heading: Heading,
    d_m: f64,
    off: i64,
    ticks: u64,
    incumbent: u64,
) -> Vec<usize> {
    let mut out = Vec::new();
    for (a, action) in ctx.scenario.actions.iter().enumerate() {
        if !action.allowed(heading) {
            continue;
        }
        if !ctx.within_limits(a, d_m, ctx.root.tick + ticks) {
            counters.pruned_limits += 1;
            continue;
        }
        let t = ticks + ctx.info[a].ticks;
        let f = t.saturating_add(bound.h(off + ctx.info[a].doff, action.heading_after(heading)));
        if f >= incumbent {
            counters.pruned_bound += 1;
            continue;
        }
        out.push(a);
    }
    out
}

fn predict_children(ctx: &Ctx<'_>, state: &PlanState, actions: &[usize]) -> Vec<Option<PlanState>> {
    actions
        .par_iter()
        .map(|&a| state.after(ctx.scenario, a, ctx.prior).ok())
        .collect()
}

fn incumbent_ticks(best: &Option<Plan>, dt: f64) -> u64 {
    best.as_ref()
        .map_or(u64::MAX, |p| (p.duration_s / dt).round() as u64)
}

/// Reconstructs the plan ending at label `id`.
fn reconstruct(ctx: &Ctx<'_>, labels: &[Label], id: usize) -> Plan {
    let mut chain = Vec::new();
    let mut cur = Some(id);
    while let Some(i) = cur {
        chain.push(i);
        cur = labels[i].parent;
    }
    chain.reverse();
    let actions: Vec<usize> = chain
        .iter()
        .skip(1)
        .filter_map(|&i| labels[i].action)
        .collect();
    let records: Vec<(f64, f64, Heading, u64)> = chain
        .iter()
        .map(|&i| {
            let l = &labels[i];
            (l.p, l.d_m, l.heading, ctx.root.tick + l.ticks)
        })
        .collect();
    ctx.build_plan(&actions, &records)
}

fn new_label(
    ctx: &Ctx<'_>,
    parent: usize,
    action: usize,
    off: i64,
    ticks: u64,
    state: PlanState,
) -> Label {
    let canonical = canonical_permutation(state.filter.landmark_labels())
        .map(|perm| permuted(state.filter.covariance(), Some(&perm)).into_owned());
    Label {
        parent: Some(parent),
        action: Some(action),
        off,
        ticks,
        d_m: state.d_m,
        heading: state.heading,
        p: state.p(ctx.scenario),
        alive: true,
        state: Some(Arc::new(state)),
        canonical,
    }
}

fn node_key(ctx: &Ctx<'_>, off: i64, s: &PlanState) -> NodeKey {
    let mut mapped: Vec<usize> = s
        .filter
        .landmark_labels()
        .iter()
        .flatten()
        .copied()
        .collect();
    mapped.sort_unstable();
    (
        off,
        s.heading.index(),
        s.tick % ctx.every,
        s.gate.key(&ctx.gate),
        mapped,
    )
}

/// Inserts `label` unless a label at its node dominates it; removes the labels it
/// dominates. Returns the new id, or `None` if it was dominated.
fn insert_dominance(
    labels: &mut Vec<Label>,
    buckets: &mut BTreeMap<NodeKey, Vec<usize>>,
    key: NodeKey,
    label: Label,
    counters: &mut SearchCounters,
) -> Option<usize> {
    let bucket = buckets.entry(key).or_default();
    let id = labels.len();
    let Some(cov) = label.covariance() else {
        // Only the root has no covariance to compare, and it joins no bucket.
        labels.push(label);
        return Some(id);
    };
    for &e in bucket.iter() {
        let other = &labels[e];
        if other.alive
            && other.ticks <= label.ticks
            && other.covariance().is_some_and(|c| loewner_le(c, cov))
        {
            counters.pruned_dominance += 1;
            return None;
        }
    }
    for &e in bucket.iter() {
        let other = &labels[e];
        if other.alive
            && label.ticks <= other.ticks
            && other.covariance().is_some_and(|c| loewner_le(cov, c))
        {
            let o = &mut labels[e];
            o.alive = false;
            o.state = None;
            o.canonical = None;
            counters.removed_dominance += 1;
        }
    }
    bucket.retain(|&e| labels[e].alive);
    bucket.push(id);
    labels.push(label);
    Some(id)
}

/// The mutable state of the exact search that expanding a label changes.
struct Frontier<'s> {
    labels: &'s mut Vec<Label>,
    buckets: &'s mut BTreeMap<NodeKey, Vec<usize>>,
    open: &'s mut BinaryHeap<(Reverse<u64>, u64, Reverse<usize>)>,
    best: &'s mut Option<Plan>,
    incumbent: &'s mut u64,
}

impl Frontier<'_> {
    /// Takes one predicted child of label `parent` (at lattice offset `off`, time `ticks`):
    /// prunes it (infeasible, bound, dominance), records it as the new incumbent if it
    /// reaches the destination, or queues it.
    fn child(
        &mut self,
        ctx: &Ctx<'_>,
        bound: &mut LowerBound,
        counters: &mut SearchCounters,
        (parent, off, ticks): (usize, i64, u64),
        a: usize,
        child: Option<PlanState>,
    ) {
        counters.generated += 1;
        let Some(child) = child.filter(|c| ctx.feasible(c)) else {
            counters.pruned_infeasible += 1;
            return;
        };
        let c_ticks = ticks + ctx.info[a].ticks;
        let c_off = off + ctx.info[a].doff;
        if c_ticks >= *self.incumbent {
            counters.pruned_bound += 1;
            return;
        }
        let reached = ctx.reached(&child);
        let key = node_key(ctx, c_off, &child);
        let mut label = new_label(ctx, parent, a, c_off, c_ticks, child);
        if reached {
            let l_id = self.labels.len();
            label.alive = false;
            label.state = None;
            self.labels.push(label);
            *self.best = Some(reconstruct(ctx, self.labels, l_id));
            *self.incumbent = c_ticks;
            return;
        }
        let f = c_ticks.saturating_add(bound.h(c_off, label.heading));
        if f >= *self.incumbent {
            counters.pruned_bound += 1;
            return;
        }
        if let Some(nid) = insert_dominance(self.labels, self.buckets, key, label, counters) {
            self.open.push((Reverse(f), c_ticks, Reverse(nid)));
        }
    }
}

/// The search's first label: the planning state itself.
fn root_label(ctx: &Ctx<'_>) -> Label {
    Label {
        parent: None,
        action: None,
        off: 0,
        ticks: 0,
        d_m: ctx.root.d_m,
        heading: ctx.root.heading,
        p: ctx.root.p(ctx.scenario),
        alive: true,
        state: Some(Arc::new(ctx.root.clone())),
        canonical: None,
    }
}

/// The exact best-first search. Returns the outcome and the proved lower bound (ticks).
fn exact(
    ctx: &Ctx<'_>,
    options: &PlanOptions,
    bound: &mut LowerBound,
    counters: &mut SearchCounters,
    mut best: Option<Plan>,
) -> (PlanOutcome, u64) {
    let dt = ctx.scenario.robot.dt_s;
    let root_h = bound.h(0, ctx.root.heading);
    let mut labels = vec![root_label(ctx)];
    // The root's mean is the filter's, not the nominal one: it joins no dominance bucket.
    let mut buckets: BTreeMap<NodeKey, Vec<usize>> = BTreeMap::new();
    let mut open: BinaryHeap<(Reverse<u64>, u64, Reverse<usize>)> = BinaryHeap::new();
    open.push((Reverse(root_h), 0, Reverse(0)));
    let mut incumbent = incumbent_ticks(&best, dt);
    while let Some(&(Reverse(f), _, Reverse(id))) = open.peek() {
        if !labels[id].alive {
            open.pop();
            continue;
        }
        if f >= incumbent {
            break;
        }
        if counters.expanded >= options.max_expansions {
            let lower = f.min(incumbent);
            let gap_s = best.as_ref().map(|p| p.duration_s - lower as f64 * dt);
            return (
                PlanOutcome::Budget {
                    best,
                    lower_bound_s: lower as f64 * dt,
                    gap_s,
                },
                lower,
            );
        }
        open.pop();
        counters.expanded += 1;
        let (heading, d_m, off, ticks) = {
            let l = &labels[id];
            (l.heading, l.d_m, l.off, l.ticks)
        };
        let Some(state) = labels[id].state.clone() else {
            continue;
        };
        let acts = candidates(ctx, bound, counters, heading, d_m, off, ticks, incumbent);
        let children = predict_children(ctx, &state, &acts);
        let mut search = Frontier {
            labels: &mut labels,
            buckets: &mut buckets,
            open: &mut open,
            best: &mut best,
            incumbent: &mut incumbent,
        };
        for (&a, child) in acts.iter().zip(children) {
            search.child(ctx, bound, counters, (id, off, ticks), a, child);
        }
        // An expanded label keeps its state: it stays in its bucket and may still dominate
        // newcomers. The root is in no bucket.
        if id == 0 {
            labels[0].state = None;
        }
    }
    match best {
        Some(plan) => {
            let lower = (plan.duration_s / dt).round() as u64;
            (PlanOutcome::Optimal { plan }, lower)
        }
        None => (PlanOutcome::Infeasible, UNREACHABLE),
    }
}

/// The beam search (heuristic).
fn beam(
    ctx: &Ctx<'_>,
    options: &PlanOptions,
    width: usize,
    bound: &mut LowerBound,
    counters: &mut SearchCounters,
    mut best: Option<Plan>,
) -> Option<Plan> {
    let dt = ctx.scenario.robot.dt_s;
    let mut labels = vec![root_label(ctx)];
    let mut level = vec![0usize];
    let mut incumbent = incumbent_ticks(&best, dt);
    while !level.is_empty() && counters.expanded < options.max_expansions {
        let mut jobs: Vec<(usize, usize)> = Vec::new();
        for &id in &level {
            if counters.expanded >= options.max_expansions {
                break;
            }
            counters.expanded += 1;
            let l = &labels[id];
            let (heading, d_m, off, ticks) = (l.heading, l.d_m, l.off, l.ticks);
            for a in candidates(ctx, bound, counters, heading, d_m, off, ticks, incumbent) {
                jobs.push((id, a));
            }
        }
        let children: Vec<Option<PlanState>> = jobs
            .par_iter()
            .map(|&(id, a)| {
                labels[id]
                    .state
                    .as_ref()
                    .and_then(|s| s.after(ctx.scenario, a, ctx.prior).ok())
            })
            .collect();
        let mut next: Vec<(u64, f64, usize)> = Vec::new();
        for (&(id, a), child) in jobs.iter().zip(children) {
            counters.generated += 1;
            let Some(child) = child.filter(|c| ctx.feasible(c)) else {
                counters.pruned_infeasible += 1;
                continue;
            };
            let c_ticks = labels[id].ticks + ctx.info[a].ticks;
            let c_off = labels[id].off + ctx.info[a].doff;
            let reached = ctx.reached(&child);
            let label = new_label(ctx, id, a, c_off, c_ticks, child);
            let l_id = labels.len();
            let f = c_ticks.saturating_add(bound.h(c_off, label.heading));
            let p = label.p;
            labels.push(label);
            if reached {
                if c_ticks < incumbent {
                    best = Some(reconstruct(ctx, &labels, l_id));
                    incumbent = c_ticks;
                }
                labels[l_id].state = None;
                continue;
            }
            if f < incumbent {
                next.push((f, p, l_id));
            }
        }
        for &id in &level {
            labels[id].state = None;
        }
        next.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.total_cmp(&b.1)).then(a.2.cmp(&b.2)));
        for (_, _, id) in next.iter().skip(width) {
            labels[*id].state = None;
        }
        next.truncate(width);
        level = next.into_iter().map(|n| n.2).collect();
    }
    best
}
