//! The Bellman residual of a solved pass, recomputed from the graph after the solve.

use super::graph::{Combine, Edges, NONE};

/// One action's successor ranges, ready for the residual: the runs of p nodes where it is
/// admissible, and every node's range as an end pair.
struct Ranges {
    /// Maximal runs `start..end` of p nodes with a successor range.
    runs: Vec<(usize, usize)>,
    /// `(lo, hi)` per p node (meaningful inside the runs).
    ends: Vec<(u32, u32)>,
    /// No range has inner nodes (`hi ≤ lo + 1`): the two ends are the whole range.
    short: bool,
}

impl Ranges {
    fn new(e: &Edges) -> Self {
        let ends: Vec<(u32, u32)> = e
            .succ_lo
            .iter()
            .copied()
            .zip(e.succ_hi.iter().copied())
            .collect();
        let mut runs = Vec::new();
        let mut start = None;
        for (b, &(l, _)) in ends.iter().enumerate() {
            match (l != NONE, start) {
                (true, None) => start = Some(b),
                (false, Some(s)) => {
                    runs.push((s, b));
                    start = None;
                }
                _ => {}
            }
        }
        if let Some(s) = start {
            runs.push((s, ends.len()));
        }
        let short = ends.iter().all(|&(l, h)| l == NONE || h <= l + 1);
        Self { runs, ends, short }
    }
}

/// The larger of two values that are never NaN (values are finite or `+∞`): a single
/// comparison, where `f64::max` also has to handle NaN.
#[inline(always)]
fn max2(a: f64, b: f64) -> f64 {
    if a > b { a } else { b }
}

/// The smaller of two values that are never NaN (see [`max2`]).
#[inline(always)]
fn min2(a: f64, b: f64) -> f64 {
    if a < b { a } else { b }
}

/// `best[b] = min(best[b], t + comb row[lo(b)..=hi(b)])` over the admissible p nodes.
#[inline(always)]
fn fold_action(best: &mut [f64], row: &[f64], r: &Ranges, t: f64, combine: Combine) {
    for &(s, e) in &r.runs {
        let (best, ends) = (&mut best[s..e], &r.ends[s..e]);
        match (combine, r.short) {
            (Combine::Max, true) => {
                for (b, &(lo, hi)) in best.iter_mut().zip(ends) {
                    *b = min2(*b, t + max2(row[lo as usize], row[hi as usize]));
                }
            }
            (Combine::Min, true) => {
                for (b, &(lo, hi)) in best.iter_mut().zip(ends) {
                    *b = min2(*b, t + min2(row[lo as usize], row[hi as usize]));
                }
            }
            _ => {
                for (b, &(lo, hi)) in best.iter_mut().zip(ends) {
                    let vals = row[lo as usize..=hi as usize].iter().copied();
                    let s = match combine {
                        Combine::Max => vals.fold(f64::NEG_INFINITY, max2),
                        Combine::Min => vals.fold(f64::INFINITY, min2),
                    };
                    *b = min2(*b, t + s);
                }
            }
        }
    }
}

/// `max |V − min_i (T_i + comb_{succ} V(succ))|` over nodes off the destination with finite
/// `V` and heading in `headings` (internal layout); `∞` if a node's `V` and the operator disagree on finiteness.
#[inline(never)]
pub(super) fn bellman_residual(
    n_p: usize,
    n_d: usize,
    edges: &[Edges],
    combine: Combine,
    value: &[f64],
    headings: std::ops::Range<usize>,
) -> f64 {
    let mut res: f64 = 0.0;
    let mut best = vec![f64::INFINITY; n_p];
    let ranges: Vec<Ranges> = edges.iter().map(Ranges::new).collect();
    for h in headings {
        for j in 1..n_d {
            best.fill(f64::INFINITY);
            for (e, r) in edges.iter().zip(&ranges) {
                let sd = e.succ_d[j];
                if !e.allowed[h] || sd == NONE {
                    continue;
                }
                let row = &value[(e.heading_after[h] * n_d + sd as usize) * n_p..][..n_p];
                fold_action(&mut best, row, r, e.duration_s, combine);
            }
            let vrow = &value[(h * n_d + j) * n_p..][..n_p];
            for (v, b) in vrow.iter().zip(&best) {
                if v.is_finite() != b.is_finite() {
                    return f64::INFINITY;
                }
                if v.is_finite() {
                    res = res.max((v - b).abs());
                }
            }
        }
    }
    res
}
