//! Exact minimum time over the continuous state, for deterministic models (`w_i0 = 0`).
//!
//! Label-setting on time (Dijkstra over the continuous states reachable from the start):
//! labels `(t, h, p, d)` are settled in order of `t`; the first label with `d ≤ 0` gives the
//! minimum time and, through parent links, its action sequence. A label is pruned when a label
//! at the same heading and distance with `p' ≤ p` was settled before (so with `t' ≤ t`).
//!
//! Pruning is exact when every `f_i` is nondecreasing on `[0, δ]` (a smaller `p` can then
//! follow any action sequence of the larger one, with `p` staying smaller):
//! [`Exact::dominance_exact`] says whether that holds. The paper's backward laws jump *down*
//! at the floor (`f(p) = 0.0005` below it, `f(0.0005) ≈ 0.00037`), so on the paper preset the
//! result is the optimum among sequences that the pruning keeps; it is still a feasible
//! sequence (re-checked by replay) and must lie within the certified bracket `[L, U]`.
//!
//! Distances are keyed to 1e-9 m, so sums of the same steps in different orders coincide.

use super::{DpError, Problem, State};
use crate::action::Heading;
use serde::{Deserialize, Serialize};
use std::cmp::Reverse;
use std::collections::{BinaryHeap, HashMap};

/// The exact optimum from a start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Exact {
    /// Minimum time (s).
    pub time_s: f64,
    /// An optimal action sequence.
    pub actions: Vec<usize>,
    /// Labels settled.
    pub labels_settled: usize,
    /// Whether dominance pruning is exact for this model (all `f_i` nondecreasing).
    pub dominance_exact: bool,
}

#[derive(Clone, Copy)]
struct Label {
    t: f64,
    h: Heading,
    p: f64,
    d: f64,
    parent: u32,
    action: u8,
}

#[derive(PartialEq)]
struct Key(f64);
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Key {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&o.0)
    }
}

fn dkey(d: f64) -> i64 {
    (d * 1e9).round() as i64
}

/// Exact minimum time from `start`; `Ok(None)` if the destination is unreachable. At most
/// `max_labels` labels are settled (error beyond).
pub fn exact_min_time(
    problem: &Problem,
    start: State,
    max_labels: usize,
) -> Result<Option<Exact>, DpError> {
    let model = problem.model();
    if let Some(a) = model.actions.iter().find(|a| a.w0 > 0.0 || a.w1 > 0.0) {
        return Err(DpError::NotDeterministic {
            action: a.action.name.clone(),
            w0: a.w0,
            w1: a.w1,
        });
    }
    let delta = problem.delta();
    let d_max = problem.d0_m().max(start.d_m) + 1e-9;
    let mut labels: Vec<Label> = Vec::new();
    let mut heap: BinaryHeap<Reverse<(Key, u32)>> = BinaryHeap::new();
    let mut best_p: HashMap<(Heading, i64), f64> = HashMap::new();
    labels.push(Label {
        t: 0.0,
        h: start.heading,
        p: start.p,
        d: start.d_m,
        parent: u32::MAX,
        action: 0,
    });
    heap.push(Reverse((Key(0.0), 0)));
    let mut settled = 0usize;
    while let Some(Reverse((_, id))) = heap.pop() {
        let l = labels[id as usize];
        if l.d <= 1e-9 {
            let mut actions = Vec::new();
            let mut k = id;
            while labels[k as usize].parent != u32::MAX {
                actions.push(labels[k as usize].action as usize);
                k = labels[k as usize].parent;
            }
            actions.reverse();
            return Ok(Some(Exact {
                time_s: l.t,
                actions,
                labels_settled: settled,
                dominance_exact: model.is_monotone(delta),
            }));
        }
        let key = (l.h, dkey(l.d));
        if best_p.get(&key).is_some_and(|&bp| bp <= l.p) {
            continue;
        }
        best_p.insert(key, l.p);
        settled += 1;
        if settled > max_labels {
            return Err(DpError::OracleBudget { labels: settled });
        }
        for (a, am) in model.actions.iter().enumerate() {
            if !am.action.allowed(l.h) {
                continue;
            }
            let p = am.p_map.eval(l.p);
            let d = am.g(l.d);
            if p > delta || d > d_max {
                continue;
            }
            let h = am.action.heading_after(l.h);
            if d > 1e-9 && best_p.get(&(h, dkey(d))).is_some_and(|&bp| bp <= p) {
                continue;
            }
            let t = l.t + am.action.duration_s;
            labels.push(Label {
                t,
                h,
                p,
                d,
                parent: id,
                action: a as u8,
            });
            heap.push(Reverse((Key(t), (labels.len() - 1) as u32)));
        }
    }
    Ok(None)
}
