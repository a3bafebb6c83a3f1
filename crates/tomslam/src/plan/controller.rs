//! The receding-horizon controller: replan from the filter at every decision step.

use super::predict::{PlanState, PriorMap};
use super::sampled::{sampled_rule, turning_back_needed};
use super::search::{PlanOptions, PlanOutcome, SearchMode, plan};
use super::turn_back::TurnBackPlanner;
use crate::control::{ControlError, Controller, DecisionContext};
use crate::scenario::Scenario;
use serde::Serialize;
use std::sync::{Arc, Mutex, OnceLock};

/// Sampled futures of the sampled search with which a [`Planner`] picks its excursion rule in
/// the turn-back regime.
pub const TURN_BACK_SEARCH_PARTICLES: usize = super::sampled::DEFAULT_PARTICLES;

/// Planning statistics of a [`Planner`], shared by its clones. Deterministic (no wall-clock
/// time: a caller that wants planning time measures around the mission).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct PlannerStats {
    /// Decision steps planned.
    pub decisions: usize,
    /// Searches that ended [`PlanOutcome::Optimal`].
    pub optimal: usize,
    /// Searches stopped by the budget.
    pub budget: usize,
    /// Searches that proved no feasible plan exists.
    pub infeasible: usize,
    /// Heuristic (beam) searches.
    pub heuristic: usize,
    /// Decision steps answered by the fallback (no plan was found).
    pub fallbacks: usize,
    /// Decision steps answered in the turn-back regime by the turn-back planner on the
    /// sampled search's rule (see [`Planner`]); not counted in the search outcomes above.
    pub turn_back: usize,
    /// Labels expanded over all decisions.
    pub expanded_total: usize,
    /// Largest number of labels expanded at one decision.
    pub expanded_max: usize,
    /// Labels generated (covariances predicted) over all decisions, incumbents included.
    pub predictions_total: usize,
}

/// The receding-horizon planner as a [`Controller`] (spec `planner:MARGIN`, or `planner` for
/// the margin [`super::DEFAULT_MARGIN`]); its name always shows the margin.
///
/// At each decision step it builds the [`PlanState`] from the filter in the
/// [`DecisionContext`] (the tick phase from `ctx.time_s`), runs [`plan`] with the previous
/// plan's remaining actions as the warm-start incumbent, and answers the plan's first
/// action. When the search finds no plan (proved infeasible, or the budget ran out before a
/// plan was found) it falls back to the allowed action with the smallest predicted next `p`
/// (ties to the action listed first) — the safest single step the prediction knows — and
/// marks the step [`FALLBACK`] ([`Controller::decided_by`]; the count is in
/// [`PlannerStats::fallbacks`] too). It stops the run after
/// [`PlanOptions::max_fallback_streak`] decisions in a row without a plan, and rather than
/// rotate on the spot more than [`PlanOptions::max_rotation_streak`] times in a row.
///
/// *The turn-back regime.* Where turning back is necessary ([`turning_back_needed`] with the
/// planner's margin: the slowest forward action driven all the way is predicted to pass
/// `δ − margin`) the best-first search finds no plan of 60–150 decisions, so with the default
/// [`SearchMode::Exact`] the planner plans over excursions instead. At its first decision
/// (once for a planner and its clones) it runs the sampled search
/// ([`super::sampled`], [`TURN_BACK_SEARCH_PARTICLES`] sampled futures) for the fastest
/// excursion rule that reaches within `δ` on every one; then at every decision it answers as
/// the turn-back planner on that rule with the fast finish
/// ([`TurnBackPlanner::with_finish`], [`super::turn_back::DEFAULT_PARTICLES`] sampled
/// futures): at each drive the fastest forward action that every sampled future shows
/// finishing within `δ − margin`, at each turn back the excursion that rollouts in sampled
/// futures show fastest, else the rule's own action. Those decisions are counted in
/// [`PlannerStats::turn_back`]. Where no rule reaches on the sampled futures, the planner
/// searches as elsewhere (and falls back as above).
#[derive(Clone)]
pub struct Planner {
    scenario: Arc<Scenario>,
    options: PlanOptions,
    /// The turn-back regime's planner (`None`: not that regime), decided once and shared.
    regime: Arc<OnceLock<Option<TurnBackPlanner>>>,
    /// This run's copy of the turn-back regime's planner.
    turn_back: Option<TurnBackPlanner>,
    remaining: Vec<usize>,
    /// Decisions in a row, in this run, answered by the fallback.
    streak: usize,
    /// Rotations in a row, in this run (no drive between them).
    spin: usize,
    /// Whether this run's last decision was the fallback's.
    fell_back: bool,
    stats: Arc<Mutex<PlannerStats>>,
}

/// The note of a step the planner's fallback took ([`Controller::decided_by`]).
pub const FALLBACK: &str = "fallback";

impl Planner {
    /// A planner for `scenario` with `options` (validated here).
    pub fn new(scenario: Arc<Scenario>, options: PlanOptions) -> Result<Self, super::PlanError> {
        options.validate(&scenario)?;
        Ok(Self {
            scenario,
            options,
            remaining: Vec::new(),
            streak: 0,
            spin: 0,
            fell_back: false,
            stats: Default::default(),
            regime: Default::default(),
            turn_back: None,
        })
    }

    /// The turn-back regime's planner for this planner (see [`Planner`]), decided at the
    /// decision `ctx` the first time it is asked: `None` outside the regime (or with a search
    /// mode other than [`SearchMode::Exact`]), and where the sampled search finds no rule.
    fn regime(&self, ctx: &DecisionContext<'_>) -> Option<&TurnBackPlanner> {
        self.regime
            .get_or_init(|| {
                let s = &*self.scenario;
                if !self.in_turn_back_regime() {
                    return None;
                }
                let root = PlanState::at_decision(s, ctx);
                let rule = sampled_rule(s, &root, self.options.margin, TURN_BACK_SEARCH_PARTICLES)?;
                TurnBackPlanner::new(
                    self.scenario.clone(),
                    rule,
                    super::turn_back::DEFAULT_PARTICLES,
                )
                .ok()
                .map(|t| t.with_finish(true))
            })
            .as_ref()
    }

    /// Whether the planner plans in its turn-back regime (see [`Planner`]): with
    /// [`SearchMode::Exact`], where [`turning_back_needed`] with its margin. The rule it then
    /// plans on is chosen at its first decision ([`Planner::turn_back_rule`]).
    pub fn in_turn_back_regime(&self) -> bool {
        self.options.mode == SearchMode::Exact
            && turning_back_needed(&self.scenario, self.options.margin).unwrap_or(false)
    }

    /// The excursion rule the planner plans on in the turn-back regime, once decided (its
    /// spec, e.g. `excursion:fwd5,fwd5,back15,0.5,0.0003`); `None` before the first decision
    /// and outside the regime.
    pub fn turn_back_rule(&self) -> Option<String> {
        self.regime
            .get()
            .and_then(Option::as_ref)
            .map(|t| t.base().setting().to_string())
    }

    /// The options.
    pub fn options(&self) -> &PlanOptions {
        &self.options
    }

    /// A snapshot of the planning statistics accumulated by this planner and its clones.
    pub fn stats(&self) -> PlannerStats {
        *self.stats.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The shared statistics cell, for callers that keep it past the controller's life.
    pub fn stats_handle(&self) -> Arc<Mutex<PlannerStats>> {
        self.stats.clone()
    }

    /// Counts `action` into the rotations in a row; stops the run instead of exceeding
    /// [`PlanOptions::max_rotation_streak`].
    fn check_spin(
        &mut self,
        ctx: &DecisionContext<'_>,
        action: usize,
    ) -> Result<usize, ControlError> {
        if !ctx.actions[action].is_rotation() {
            self.spin = 0;
            return Ok(action);
        }
        let limit = self.options.max_rotation_streak;
        if limit > 0 && self.spin >= limit {
            return Err(ControlError::Stalled {
                rotations: self.spin,
                p: ctx.p,
                d_m: ctx.d_m,
            });
        }
        self.spin += 1;
        Ok(action)
    }

    fn fallback(&self, ctx: &DecisionContext<'_>, root: &PlanState) -> Result<usize, ControlError> {
        let mut best: Option<(f64, usize)> = None;
        for i in ctx.allowed() {
            let p = root
                .after(&self.scenario, i, self.options.prior_map)
                .map_or(f64::INFINITY, |s| s.p(&self.scenario));
            if best.is_none_or(|(b, _)| p < b) {
                best = Some((p, i));
            }
        }
        best.map(|b| b.1)
            .ok_or_else(|| ControlError::NoAdmissibleAction {
                p: ctx.p,
                d_m: ctx.d_m,
                heading: ctx.heading,
                reason: "the heading allows no action of the scenario".to_owned(),
            })
    }
}

impl Controller for Planner {
    fn name(&self) -> String {
        let mut name = format!("planner:{}", self.options.margin);
        if self.options.prior_map == PriorMap::Scenario {
            name.push_str(" (prior map)");
        }
        name
    }

    fn decided_by(&self) -> Option<&str> {
        self.fell_back.then_some(FALLBACK)
    }

    fn choose(&mut self, ctx: &DecisionContext<'_>) -> Result<usize, ControlError> {
        self.fell_back = false;
        if self.turn_back.is_none() {
            self.turn_back = self.regime(ctx).cloned();
        }
        if let Some(t) = self.turn_back.as_mut() {
            let a = t.choose(ctx)?;
            let mut s = self.stats.lock().unwrap_or_else(|e| e.into_inner());
            s.decisions += 1;
            s.turn_back += 1;
            drop(s);
            return self.check_spin(ctx, a);
        }
        let root = PlanState::at_decision(&self.scenario, ctx);
        let warm = std::mem::take(&mut self.remaining);
        let mut options = self.options.clone();
        if !warm.is_empty() {
            options.max_expansions = options.max_expansions.min(options.replan_expansions);
        }
        let report = plan(&self.scenario, &root, &options, Some(&warm)).map_err(|e| {
            ControlError::NoAdmissibleAction {
                p: ctx.p,
                d_m: ctx.d_m,
                heading: ctx.heading,
                reason: e.to_string(),
            }
        })?;
        let chosen = report
            .outcome
            .plan()
            .and_then(|p| p.actions.first().map(|&a| (a, p.actions[1..].to_vec())))
            .filter(|(a, _)| ctx.actions[*a].allowed(ctx.heading));
        self.streak = if chosen.is_none() { self.streak + 1 } else { 0 };
        let limit = self.options.max_fallback_streak;
        let gives_up = limit > 0 && self.streak >= limit;
        let taken = match chosen {
            Some((a, rest)) => {
                self.remaining = rest;
                Ok((a, false))
            }
            None if gives_up => Err(ControlError::GaveUp {
                decisions: self.streak,
                p: ctx.p,
                d_m: ctx.d_m,
            }),
            None => self.fallback(ctx, &root).map(|a| (a, true)),
        }
        .and_then(|(a, fell_back)| Ok((self.check_spin(ctx, a)?, fell_back)));
        let mut s = self.stats.lock().unwrap_or_else(|e| e.into_inner());
        s.decisions += 1;
        match report.outcome {
            PlanOutcome::Optimal { .. } => s.optimal += 1,
            PlanOutcome::Budget { .. } => s.budget += 1,
            PlanOutcome::Infeasible => s.infeasible += 1,
            PlanOutcome::Heuristic { .. } | PlanOutcome::Sampled { .. } => s.heuristic += 1,
        }
        s.expanded_total += report.counters.expanded;
        s.expanded_max = s.expanded_max.max(report.counters.expanded);
        s.predictions_total += report.counters.generated + report.counters.incumbent_predictions;
        // A fallback is counted once it is taken: not when the rotation rule stops the run.
        if let Ok((_, true)) = taken {
            s.fallbacks += 1;
        }
        self.fell_back = matches!(taken, Ok((_, true)));
        taken.map(|(a, _)| a)
    }

    fn reset(&mut self) {
        self.remaining.clear();
        self.fell_back = false;
        self.streak = 0;
        self.spin = 0;
        self.turn_back = None;
    }

    /// Plans to the leg's stop on the leg's scenario; the turn-back regime is decided afresh
    /// for the leg (at its first decision), by this run alone.
    fn start_leg(&mut self, leg: &crate::control::LegStart) {
        self.scenario = leg.scenario.clone();
        self.regime = Default::default();
        self.remaining.clear();
        self.streak = 0;
        self.turn_back = None;
    }
}
