//! The Bellman residual of a solved pass, recomputed from the graph after the solve.

use super::NONE;
use super::graph::Edges;
use super::label_setting::Combine;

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
    // Successor ranges as end pairs, inadmissible ones pointing at a padding `∞` after the
    // row; `short` if no range has inner nodes, so the loop below needs no branch.
    let ends: Vec<(Vec<(u32, u32)>, bool)> = edges
        .iter()
        .map(|e| {
            let v: Vec<(u32, u32)> = e
                .succ_lo
                .iter()
                .zip(&e.succ_hi)
                .map(|(&l, &h)| {
                    if l == NONE {
                        (n_p as u32, n_p as u32)
                    } else {
                        (l, h)
                    }
                })
                .collect();
            let short = v.iter().all(|&(l, h)| h <= l + 1);
            (v, short)
        })
        .collect();
    let mut row = vec![f64::INFINITY; n_p + 1];
    for h in headings {
        for j in 1..n_d {
            best.fill(f64::INFINITY);
            for (e, (ends, short)) in edges.iter().zip(&ends) {
                let sd = e.succ_d[j];
                if !e.allowed[h] || sd == NONE {
                    continue;
                }
                row[..n_p].copy_from_slice(
                    &value[(e.heading_after[h] * n_d + sd as usize) * n_p..][..n_p],
                );
                let t = e.duration_s;
                match (combine, *short) {
                    (Combine::Max, true) => {
                        for (b, &(lo, hi)) in best.iter_mut().zip(ends) {
                            *b = b.min(t + row[lo as usize].max(row[hi as usize]));
                        }
                    }
                    (Combine::Min, true) => {
                        for (b, &(lo, hi)) in best.iter_mut().zip(ends) {
                            *b = b.min(t + row[lo as usize].min(row[hi as usize]));
                        }
                    }
                    _ => {
                        for (b, &(lo, hi)) in best.iter_mut().zip(ends) {
                            let vals = row[lo as usize..=hi as usize].iter().copied();
                            let s = match combine {
                                Combine::Max => vals.fold(f64::NEG_INFINITY, f64::max),
                                Combine::Min => vals.fold(f64::INFINITY, f64::min),
                            };
                            *b = b.min(t + s);
                        }
                    }
                }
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
