//! The beam search: a heuristic that keeps the best labels per depth.

use super::bound::LowerBound;
use super::context::{Ctx, candidates, incumbent_ticks, new_label, reconstruct, root_label};
use super::{Plan, PlanOptions, SearchCounters};
use crate::plan::predict::PlanState;
use rayon::prelude::*;

/// The beam search (heuristic).
pub(super) fn beam(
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
