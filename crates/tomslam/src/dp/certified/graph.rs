//! The graphs of the two passes: per action, the p-successor ranges of every cell and the
//! d-successor of every d node, and their inverses (predecessor lists, CSR).

use crate::action::Heading;
use crate::dp::Problem;
use crate::dp::grid::Grid;
use crate::model::ActionModel;

/// No action / inadmissible successor.
pub const NONE: u32 = u32::MAX;

/// How an action's several successors combine.
#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Combine {
    /// Worst successor (upper bound, robust max): Knuth's generalisation of Dijkstra.
    Max,
    /// Best successor (lower bound).
    Min,
}

/// Per-action successor tables on a grid: p successors are node ranges `lo..=hi`.
pub(super) struct Edges {
    pub(super) duration_s: f64,
    pub(super) allowed: [bool; 2],
    pub(super) heading_after: [usize; 2],
    pub(super) succ_lo: Vec<u32>,
    pub(super) succ_hi: Vec<u32>,
    pub(super) succ_d: Vec<u32>,
}

fn d_successors(grid: &Grid, am: &ActionModel, up: bool) -> Vec<u32> {
    let tol = grid.d_tol();
    let dd = am.action.delta_d_m();
    grid.d_nodes
        .iter()
        .map(|&d| {
            let x = d + dd;
            if x <= tol {
                0
            } else {
                let s = if up { grid.d_up(x) } else { grid.d_down(x) };
                s.map_or(NONE, |j| j as u32)
            }
        })
        .collect()
}

/// The image `[inf, sup]` of each upper cell `[p_{a−1}, p_a]` under `f` (node 0: `{0}`),
/// widened by the bound's part proportional to `p` at its largest in the cell: every outcome
/// `f(p) + w`, `|w| ≤ w_i0 + w_i1 p`, lies in `[inf − w_i0, sup + w_i0]`.
pub fn upper_cell_images(grid: &Grid, am: &ActionModel) -> Vec<(f64, f64)> {
    widen_upper(grid, am, raw_upper_images(grid, am))
}

/// The images `[inf f, sup f]` of the upper cells, without the model error.
pub(super) fn raw_upper_images(grid: &Grid, am: &ActionModel) -> Vec<(f64, f64)> {
    (0..grid.n_p())
        .map(|a| {
            let lo = if a == 0 { 0.0 } else { grid.p_nodes[a - 1] };
            let hi = grid.p_nodes[a];
            (am.p_map.inf_on(lo, hi), am.p_map.sup_on(lo, hi))
        })
        .collect()
}

/// [`raw_upper_images`] widened by `±w_i1 p` at the cell's largest `p`.
pub(super) fn widen_upper(
    grid: &Grid,
    am: &ActionModel,
    mut raw: Vec<(f64, f64)>,
) -> Vec<(f64, f64)> {
    if am.w1 > 0.0 {
        for (a, img) in raw.iter_mut().enumerate() {
            let w = am.w1 * grid.p_nodes[a];
            *img = (img.0 - w, img.1 + w);
        }
    }
    raw
}

/// The lower cells' images from the raw upper ones (lower cell `a`, `[p_a, p_{a+1}]`, is upper
/// cell `a + 1`; the last is `{p_last}`), shifted by `w_i1 p` over the cell.
pub(super) fn lower_from_raw_upper(
    grid: &Grid,
    am: &ActionModel,
    raw: &[(f64, f64)],
) -> Vec<(f64, f64)> {
    let n = grid.n_p();
    let last = grid.p_nodes[n - 1];
    raw[1..]
        .iter()
        .copied()
        .chain(std::iter::once((
            am.p_map.inf_on(last, last),
            am.p_map.sup_on(last, last),
        )))
        .enumerate()
        .map(|(a, (inf, sup))| {
            let lo = grid.p_nodes[a];
            let hi = grid.p_nodes[(a + 1).min(n - 1)];
            (inf + am.w1 * lo, sup + am.w1 * hi)
        })
        .collect()
}

/// The image of each lower cell `[p_a, p_{a+1}]` (last node: `{δ}`) under `f + w_i1 p`: the
/// worst outcomes `f(p) + w_i0 + w_i1 p` lie in `[inf + w_i0, sup + w_i0]`.
pub fn lower_cell_images(grid: &Grid, am: &ActionModel) -> Vec<(f64, f64)> {
    lower_from_raw_upper(grid, am, &raw_upper_images(grid, am))
}

#[inline(never)]
/// `images[a]` are action `a`'s [`upper_cell_images`] or [`lower_cell_images`] (per `up`).
pub(super) fn build_edges(
    problem: &Problem,
    grid: &Grid,
    up: bool,
    images: &[Vec<(f64, f64)>],
) -> Vec<Edges> {
    let delta = problem.delta();
    problem
        .model()
        .actions
        .iter()
        .zip(images)
        .map(|(am, images)| {
            let mut succ_lo = Vec::with_capacity(images.len());
            let mut succ_hi = Vec::with_capacity(images.len());
            for (a, &(inf, sup)) in images.iter().enumerate() {
                let lo = (inf - am.w0).max(0.0);
                let hi = sup + am.w0;
                // The margin at the cell's largest p (upper cell a: [p_{a-1}, p_a]) and at its
                // smallest (lower cell a: [p_a, p_{a+1}]): node a either way.
                let margin = am.margin * grid.p_nodes[a];
                let range = if up {
                    // Every outcome must keep p <= delta - m p (eq. 14).
                    if hi + margin > delta {
                        None
                    } else {
                        grid.p_up(lo).zip(grid.p_up(hi))
                    }
                } else if inf + am.w0 + margin > delta {
                    // Not admissible anywhere in the cell.
                    None
                } else {
                    // Outcomes with w = w0 that stay in the domain.
                    let a = grid.p_down(inf + am.w0);
                    let b = grid.p_down(hi.min(delta));
                    a.zip(b)
                };
                let (l, h) = range.map_or((NONE, NONE), |(l, h)| (l as u32, h as u32));
                succ_lo.push(l);
                succ_hi.push(h);
            }
            Edges {
                duration_s: am.action.duration_s,
                allowed: [
                    am.action.allowed(Heading::TowardGoal),
                    am.action.allowed(Heading::TowardStart),
                ],
                heading_after: [
                    am.action.heading_after(Heading::TowardGoal).index(),
                    am.action.heading_after(Heading::TowardStart).index(),
                ],
                succ_lo,
                succ_hi,
                succ_d: d_successors(grid, am, up),
            }
        })
        .collect()
}

/// Inverse of a range-valued successor map as CSR `(offsets, items)`: for each target `b`, the
/// sources `a` with `lo(a) <= b <= hi(a)`.
pub(super) fn invert_ranges(lo: &[u32], hi: &[u32], n: usize) -> (Vec<u32>, Vec<u32>) {
    let mut off = vec![0u32; n + 1];
    for (&l, &h) in lo.iter().zip(hi) {
        if l != NONE {
            for b in l..=h {
                off[b as usize + 1] += 1;
            }
        }
    }
    for k in 0..n {
        off[k + 1] += off[k];
    }
    let mut fill = off.clone();
    let mut items = vec![0u32; off[n] as usize];
    for (a, (&l, &h)) in lo.iter().zip(hi).enumerate() {
        if l != NONE {
            for b in l..=h {
                items[fill[b as usize] as usize] = a as u32;
                fill[b as usize] += 1;
            }
        }
    }
    (off, items)
}

pub(super) fn invert(succ: &[u32], n: usize) -> (Vec<u32>, Vec<u32>) {
    invert_ranges(succ, succ, n)
}
