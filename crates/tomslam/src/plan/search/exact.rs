//! The exact best-first (A*) search, with its dominance buckets.

use super::bound::{LowerBound, UNREACHABLE};
use super::context::{
    Ctx, Label, candidates, incumbent_ticks, new_label, predict_children, reconstruct, root_label,
};
use super::{Plan, PlanOptions, PlanOutcome, SearchCounters};
use crate::plan::dominance::loewner_le;
use crate::plan::predict::PlanState;
use std::cmp::Reverse;
use std::collections::{BTreeMap, BinaryHeap};

/// Dominance key: decision node (distance offset, heading, tick phase, the viewpoint gate's
/// [`FusionGate::key`]) and mapped set.
type NodeKey = (i64, usize, u64, Vec<u64>, Vec<usize>);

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

/// The exact best-first search. Returns the outcome and the proved lower bound (ticks).
pub(super) fn exact(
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
