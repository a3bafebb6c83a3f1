//! The certified solver: guaranteed upper and lower bounds on the minimum time.
//!
//! # Upper bound and its control law
//! On grid nodes `p_0 = 0 < … < p_{N−1} = δ` (uniform, plus a node at each map floor and one
//! just below it) and `d_0 = 0 < … < d_{M−1} = d0`, node `a` stands for the p-cell
//! `(p_{a−1}, p_a]`. Action `i` maps the cell into `I = [inf f_i − w_i0, sup f_i + w_i0]`
//! (exact [`PMap::inf_on`](crate::model::PMap::inf_on)/`sup_on` over the cell); its successors
//! are *all* nodes whose cells meet `I`, at `d`-node `⌈d_b + Δd_i⌉`. It is admissible iff
//! `sup f_i + w_i0 ≤ δ` (eq. 14) and `d_b + Δd_i ≤ d0`. The upper value is the min–max
//! `U(a) = min_i T_i + max_{b ∈ succ_i(a)} U(b)`.
//!
//! *Certificate.* Let the law at a continuous state `(h, p, d)` take the action stored at
//! `(h, ⌈p⌉, ⌈d⌉)`. For every admissible `w` the true next `p' = f_i(p) + w` lies in `I`, so
//! `p' ≤ δ` and `⌈p'⌉` is one of the successors; `d' ≤ d_b + Δd_i` (exact in `d`, see
//! [`super::grid::exact_n_d`], otherwise rounded up, safe because `U` at a fixed `p`-node only
//! grows with `d` through the same argument on the monotone `g_i`). Hence `U(⌈p'⌉, ⌈d'⌉) ≤
//! U − T_i`, and by induction the law reaches the destination, never violates `p ≤ δ` and takes
//! at most `U(h, ⌈p⌉, ⌈d⌉)` seconds against every `w` sequence. No monotonicity of `f_i` is
//! needed: the paper's floor makes the backward maps jump down, and the optimum uses it.
//!
//! *Robust max.* The max over `w ∈ [−w_i0, w_i0]` of eq. (16) is taken exactly, as the max
//! over every cell the outcomes can land in (no shortcut); tests compare with a brute-force
//! max over sampled `w`.
//!
//! # Lower bound
//! Node `a` stands for the cell `[p_a, p_{a+1})`. Action `i` is admissible if
//! `inf f_i + w_i0 ≤ δ` on the cell; its successors are the cells met by
//! `[inf f_i + w_i0, sup f_i + w_i0] ∩ [0, δ]`, at `d`-node `⌊d_b + Δd_i⌋`, and
//! `L(a) = min_i T_i + min_b L(b)`. Every true transition from the cell with `w = w_i0` is
//! represented, and one outcome bounds the max of eq. (16) from below, so
//! `L(h, a, b) ≤ V(h, p, d)` on the whole cell.
//!
//! # Algorithm
//! Both graphs are solved by label-setting from the destination on the reversed graph:
//! Dijkstra for `L`, Knuth's generalisation for the min–max `U` (an action becomes available
//! at a node when its last successor is settled, with that successor's value, the largest). The durations take few distinct values (two for the paper), so one FIFO queue per
//! duration replaces the heap: labels enter each queue in nondecreasing order, and the
//! smallest queue head is always the next label to settle. Each edge is relaxed once:
//! `O(E)` time, no iteration count, zero Bellman residual by construction (checked after the
//! solve). Rotation cycles cost time and so are never taken twice. The two passes are
//! independent and run on two threads (above 2000 nodes); each is sequential, so the result
//! does not depend on the thread count.

mod graph;
mod label_setting;
mod residual;
mod threads;

pub use graph::{NONE, lower_cell_images, upper_cell_images};
pub use label_setting::NO_ACTION;

use super::grid::{Grid, check_size, exact_n_d};
use super::law::{ControlLaw, Lookup};
use super::{DpError, Problem, SolverReport, Unreachable};
use crate::action::Heading;
use crate::progress::{Progress, Silent};
use serde::{Deserialize, Serialize};

/// Grid sizes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolveOptions {
    /// p nodes on `[0, δ]` (default [`DEFAULT_N_P`]).
    pub n_p: usize,
    /// d nodes on `[0, d0]`; `None` picks the smallest `n ≥ 100` that makes every step a
    /// multiple of the spacing (exact `d`), or 100 if none up to 20 000 exists.
    pub n_d: Option<usize>,
}

/// Default number of p nodes. With 2000 nodes the paper preset's certified rollout from
/// `(0, 26 m)` lies within 2 % of the exact optimum (tested in `tests/it/dp_paper.rs`).
pub const DEFAULT_N_P: usize = 2000;

impl Default for SolveOptions {
    fn default() -> Self {
        Self {
            n_p: DEFAULT_N_P,
            n_d: None,
        }
    }
}

/// Resolves the d grid size for a problem (see [`SolveOptions::n_d`]).
pub fn resolve_n_d(problem: &Problem, n_d: Option<usize>) -> usize {
    n_d.unwrap_or_else(|| {
        let steps: Vec<f64> = problem
            .model()
            .actions
            .iter()
            .map(|a| a.action.delta_d_m())
            .collect();
        exact_n_d(problem.d0_m(), &steps, 100, 20_000).unwrap_or(100)
    })
}

/// The certified solution.
#[derive(Clone, Debug)]
pub struct CertifiedSolution {
    /// The grid.
    pub grid: Grid,
    /// Upper bound `U`, indexed by [`CertifiedSolution::index`].
    pub upper: Vec<f64>,
    /// Lower bound `L`.
    pub lower: Vec<f64>,
    /// Action of the certified law per node ([`NO_ACTION`] at the destination or where `U = ∞`).
    pub policy: Vec<u8>,
    /// Upper pass report.
    pub upper_report: SolverReport,
    /// Lower pass report.
    pub lower_report: SolverReport,
    /// Successor tables of the upper graph, per action: `(first p successor, last p successor`
    /// per p node, `d successor per d node)`, [`NONE`] where inadmissible.
    pub upper_edges: Vec<(Vec<u32>, Vec<u32>, Vec<u32>)>,
}

impl CertifiedSolution {
    /// Node index of `(heading, p node, d node)`.
    pub fn index(&self, h: Heading, i: usize, j: usize) -> usize {
        (h.index() * self.grid.n_p() + i) * self.grid.n_d() + j
    }
    /// The bracket `[L, U]` at a continuous state (`L` uses rounded-down, `U` rounded-up
    /// nodes); `(∞, ∞)` outside the domain.
    pub fn bracket(&self, h: Heading, p: f64, d_m: f64) -> (f64, f64) {
        let g = &self.grid;
        if d_m <= g.d_tol() {
            return (0.0, 0.0);
        }
        let lo = match (g.p_down(p), g.d_down(d_m)) {
            (Some(i), Some(j)) => self.lower[self.index(h, i, j)],
            _ => f64::INFINITY,
        };
        let up = match (g.p_up(p), g.d_up(d_m)) {
            (Some(i), Some(j)) => self.upper[self.index(h, i, j)],
            _ => f64::INFINITY,
        };
        (lo, up)
    }
    /// Why node `(h, i, j)` has `U = ∞` (`None` if finite).
    pub fn reason(&self, problem: &Problem, h: Heading, i: usize, j: usize) -> Option<Unreachable> {
        let k = self.index(h, i, j);
        if self.upper[k].is_finite() {
            return None;
        }
        let any = problem.model().actions.iter().enumerate().any(|(a, am)| {
            am.action.allowed(h)
                && self.upper_edges[a].0[i] != NONE
                && self.upper_edges[a].2[j] != NONE
        });
        Some(if any {
            Unreachable::NoPathToDestination
        } else {
            Unreachable::NoAdmissibleAction
        })
    }
    /// The certified control law (rounding up), taking the solution's tables instead of
    /// copying them.
    pub fn into_control_law(self, problem: &Problem) -> ControlLaw {
        ControlLaw::from_parts(
            problem.model().action_names(),
            [self.grid.p_nodes.clone(), self.grid.p_nodes],
            self.grid.d_nodes,
            Lookup::RoundUp,
            self.policy,
            self.upper,
        )
    }
    /// The certified control law (rounding up).
    pub fn control_law(&self, problem: &Problem) -> ControlLaw {
        ControlLaw::from_parts(
            problem.model().action_names(),
            [self.grid.p_nodes.clone(), self.grid.p_nodes.clone()],
            self.grid.d_nodes.clone(),
            Lookup::RoundUp,
            self.policy.clone(),
            self.upper.clone(),
        )
    }
}

/// Solves for the certified upper bound, its law and the lower bound.
pub fn solve_certified(
    problem: &Problem,
    opts: &SolveOptions,
) -> Result<CertifiedSolution, DpError> {
    solve_certified_with_progress(problem, opts, &Silent)
}

/// As [`solve_certified`], reporting the nodes settled by the upper and then the lower pass as
/// one stage of `2 · nodes` units.
pub fn solve_certified_with_progress(
    problem: &Problem,
    opts: &SolveOptions,
    progress: &dyn Progress,
) -> Result<CertifiedSolution, DpError> {
    let n_d = resolve_n_d(problem, opts.n_d);
    check_size(opts.n_p, n_d)?;
    let breaks: Vec<f64> = problem
        .model()
        .actions
        .iter()
        .filter_map(|a| match a.p_map {
            crate::model::PMap::PowerLaw { p_floor, .. } => Some(p_floor),
            _ => None,
        })
        .collect();
    let grid = Grid::with_breakpoints(problem.delta(), problem.d0_m(), opts.n_p, n_d, &breaks)?;
    let n_p = grid.n_p();
    if n_p > u16::MAX as usize {
        return Err(DpError::TooManyPNodes {
            n_p,
            max: u16::MAX as usize,
        });
    }
    let passes = threads::run_passes(problem, &grid, &mut stage_progress(progress))?;
    Ok(CertifiedSolution {
        grid,
        upper: passes.upper,
        lower: passes.lower,
        policy: passes.policy,
        upper_report: passes.upper_report,
        lower_report: passes.lower_report,
        upper_edges: passes
            .upper_edges
            .into_iter()
            .map(|e| (e.succ_lo, e.succ_hi, e.succ_d))
            .collect(),
    })
}

/// Turns the passes' `(settled, total)` reports — each pass counting from zero — into one
/// progress stage of both passes.
fn stage_progress(progress: &dyn Progress) -> impl FnMut(usize, usize) + '_ {
    let (mut done, mut offset, mut total) = (0u64, 0u64, 0u64);
    move |k: usize, n: usize| {
        let (k, n) = (k as u64, n as u64);
        if total == 0 {
            total = n;
            progress.stage("solve", 2 * n);
        }
        if k + offset < done {
            offset = done;
        }
        let now = (k + offset).min(2 * total);
        progress.advance(now - done);
        done = now;
    }
}

/// Checks the start: an error if it is provably unreachable or has no certified law.
pub fn check_start(problem: &Problem, sol: &CertifiedSolution) -> Result<(f64, f64), DpError> {
    let s = problem.start();
    let (lo, up) = sol.bracket(s.heading, s.p, s.d_m);
    if lo.is_infinite() {
        let g = &sol.grid;
        let i = g.p_up(s.p).unwrap_or(g.n_p() - 1);
        let j = g.d_up(s.d_m).unwrap_or(g.n_d() - 1);
        return Err(DpError::UnreachableStart {
            heading: s.heading,
            p0: s.p,
            d0_m: s.d_m,
            delta: problem.delta(),
            reason: sol
                .reason(problem, s.heading, i, j)
                .unwrap_or(Unreachable::NoPathToDestination),
        });
    }
    if up.is_infinite() {
        return Err(DpError::NotCertified {
            p0: s.p,
            d0_m: s.d_m,
            delta: problem.delta(),
            n_p: sol.grid.n_p(),
            n_d: sol.grid.n_d(),
            lower: lo,
        });
    }
    Ok((lo, up))
}
