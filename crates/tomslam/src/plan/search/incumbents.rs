//! The first incumbent of a search: the warm start, the speed-mix heuristic and the
//! predictive turn-back heuristic.

use super::context::Ctx;
use super::{IncumbentSource, Plan, PlanOptions, SearchCounters};
use crate::action::{Heading, Motion};
use crate::plan::predict::PlanState;
use crate::plan::settings::D_REACHED_M;
use rayon::prelude::*;
use std::collections::BTreeMap;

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

/// The first incumbent: the warm start, then the speed-mix heuristic if it can do better.
pub(super) fn first_incumbent(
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
