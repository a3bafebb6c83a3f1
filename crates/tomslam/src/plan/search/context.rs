//! The labels of a search and its shared, read-only context: building a [`Plan`] from the
//! decision steps, the candidate children of a label, and the root and child labels.

use super::bound::{ActionInfo, LowerBound};
use super::{D_QUANTUM_M, Plan, PlanOptions, PlannedStep, SearchCounters};
use crate::action::{Heading, Motion};
use crate::ekf::gate::GateThreshold;
use crate::plan::dominance::{canonical_permutation, permuted};
use crate::plan::predict::{PlanState, PriorMap, action_ticks, scan_every};
use crate::plan::settings::D_REACHED_M;
use crate::scenario::Scenario;
use nalgebra::DMatrix;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::sync::Arc;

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

/// One label of the search: a decision node reached by an action sequence.
pub(super) struct Label {
    parent: Option<usize>,
    action: Option<usize>,
    pub(super) off: i64,
    pub(super) ticks: u64,
    pub(super) d_m: f64,
    pub(super) heading: Heading,
    pub(super) p: f64,
    pub(super) alive: bool,
    /// Kept while the label is alive, for expansion and dominance tests.
    pub(super) state: Option<Arc<PlanState>>,
    /// The covariance in canonical beacon order, when the state order differs from it.
    pub(super) canonical: Option<DMatrix<f64>>,
}

impl Label {
    pub(super) fn covariance(&self) -> Option<&DMatrix<f64>> {
        self.canonical
            .as_ref()
            .or_else(|| self.state.as_ref().map(|s| s.filter.covariance()))
    }
}

/// Shared, read-only context of one search.
pub(super) struct Ctx<'a> {
    pub(super) scenario: &'a Scenario,
    pub(super) root: &'a PlanState,
    pub(super) prior: PriorMap,
    pub(super) limit: f64,
    pub(super) info: Vec<ActionInfo>,
    pub(super) every: u64,
    pub(super) gate: GateThreshold,
    time_limit_ticks: u64,
}

impl Ctx<'_> {
    pub(super) fn feasible(&self, s: &PlanState) -> bool {
        let p = s.p(self.scenario);
        p.is_finite() && p <= self.limit
    }

    pub(super) fn reached(&self, s: &PlanState) -> bool {
        s.d_m <= D_REACHED_M
    }

    /// Whether `action` may follow at a node with distance `d_m` at absolute tick `tick`: not
    /// past the start, not into the time limit (the heading is checked by the caller).
    pub(super) fn within_limits(&self, action: usize, d_m: f64, tick: u64) -> bool {
        let a = &self.scenario.actions[action];
        let d_next = d_m + a.delta_d_m();
        let t_next = tick + self.info[action].ticks;
        let reaches = d_next <= D_REACHED_M;
        d_next <= self.scenario.d0_m() + 1e-9 && (reaches || t_next < self.time_limit_ticks)
    }

    pub(super) fn build_plan(
        &self,
        actions: &[usize],
        states: &[(f64, f64, Heading, u64)],
    ) -> Plan {
        plan_of(self.scenario, self.root.tick, actions, states)
    }

    /// Predicts `actions` from the root; the plan if every step stays feasible and the last
    /// reaches the destination. `cache` shares prefixes between calls.
    pub(super) fn rollout(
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

/// The search context: per-action lattice steps and the limits.
pub(super) fn context<'a>(
    scenario: &'a Scenario,
    root: &'a PlanState,
    options: &PlanOptions,
) -> Ctx<'a> {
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

/// Candidate children of a label that survive the limits and the bound, in action order.
#[allow(clippy::too_many_arguments)]
pub(super) fn candidates(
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

pub(super) fn predict_children(
    ctx: &Ctx<'_>,
    state: &PlanState,
    actions: &[usize],
) -> Vec<Option<PlanState>> {
    let prepared = state.prepare(ctx.scenario);
    actions
        .par_iter()
        .map(|&a| prepared.after(ctx.scenario, a, ctx.prior).ok())
        .collect()
}

pub(super) fn incumbent_ticks(best: &Option<Plan>, dt: f64) -> u64 {
    best.as_ref()
        .map_or(u64::MAX, |p| (p.duration_s / dt).round() as u64)
}

/// Reconstructs the plan ending at label `id`.
pub(super) fn reconstruct(ctx: &Ctx<'_>, labels: &[Label], id: usize) -> Plan {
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

pub(super) fn new_label(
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

/// The search's first label: the planning state itself.
pub(super) fn root_label(ctx: &Ctx<'_>) -> Label {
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
