//! The certified solver: guaranteed upper and lower bounds on the minimum time.
//!
//! # Upper bound and its control law
//! On grid nodes `p_0 = 0 < … < p_{N−1} = δ`, `d_0 = 0 < … < d_{M−1} = d0`, action `i` at node
//! `(h, a, b)` leads to node `(h_i(h), ⌈F_a + w_i0⌉, ⌈d_b + Δd_i⌉)`, where
//! `F_a = sup_{q ∈ [0, p_a]} f_i(q)` (exact, [`PMap::sup_on`](crate::model::PMap::sup_on))
//! and `⌈·⌉` is the first node at or above. It is admissible iff `F_a + w_i0 ≤ δ` and
//! `d_b + Δd_i ≤ d0`. Every successor index is nondecreasing in `(a, b)` and the admissible
//! sets shrink, so the shortest-path value `U` of this graph is nondecreasing in `(a, b)`
//! (apply the optimal action sequence of the larger node to the smaller one).
//!
//! *Certificate.* Let the law at a continuous state `(h, p, d)` take the action stored at
//! `(h, ⌈p⌉, ⌈d⌉)`. The true next error bound is `f_i(p) + w ≤ F_a + w_i0 ≤ δ`, so the action is
//! admissible for every `w`, and the next state rounds up to a node at or below the graph
//! successor; by monotonicity its `U` is at most `U(h, a, b) − T_i`. By induction the law
//! reaches the destination, never violates `p ≤ δ`, and takes at most `U(h, ⌈p⌉, ⌈d⌉)` seconds
//! against every admissible `w` sequence.
//!
//! *Robust max.* Because `U` is nondecreasing in `p`, `max_{|w| ≤ w_i0} U(⌈F_a + w⌉) =
//! U(⌈F_a + w_i0⌉)`: the max of eq. (16) is taken at the upper end. The tests compare this
//! with a brute-force max over sampled `w`.
//!
//! # Lower bound
//! Node `(h, a, b)` stands for the cell `[p_a, p_{a+1}) × [d_b, d_{b+1})`. Action `i` leads to
//! `(h_i(h), ⌊G_a + w_i0⌋, ⌊d_b + Δd_i⌋)` with `G_a = inf_{q ∈ [p_a, δ]} f_i(q)`, admissible iff
//! `G_a + w_i0 ≤ δ` and `d_b + Δd_i ≤ d0`. Every true transition from the cell is admissible here
//! and lands in a cell at or above this successor, and the one outcome `w = w_i0` bounds the
//! max from below, so `L(h, a, b) ≤ V(h, p, d)` for every state of the cell. This holds for
//! any `f_i`, monotone or not.
//!
//! # Algorithm
//! Both graphs are solved by label-setting from the destination (Dijkstra on the reversed
//! graph). The durations take few distinct values (two for the paper), so one FIFO queue per
//! duration replaces the heap: labels enter each queue in nondecreasing order, and the
//! smallest queue head is always the next label to settle. Each edge is relaxed once:
//! `O(E)` time, no iteration count, zero Bellman residual by construction (checked after the
//! solve). Rotation cycles cost time and so are never taken twice.

use super::grid::{Grid, check_size, exact_n_d};
use super::law::{ControlLaw, Lookup};
use super::{DpError, Problem, Termination, Unreachable};
use crate::action::Heading;
use crate::model::ActionModel;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// No action / inadmissible successor.
pub const NONE: u32 = u32::MAX;
/// "No action" in a policy table.
pub const NO_ACTION: u8 = u8::MAX;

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
/// `(0, 26 m)` lies within 2 % of the exact optimum (tested in `tests/dp_paper.rs`).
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

/// Report of one label-setting pass.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PassReport {
    /// Nodes with finite value.
    pub finite_nodes: usize,
    /// Edges relaxed.
    pub edges_relaxed: u64,
    /// Largest Bellman residual over finite nodes, recomputed after the solve.
    pub residual: f64,
    /// Label-setting always exhausts its queue: [`Termination::Converged`].
    pub termination: Termination,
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
    pub upper_report: PassReport,
    /// Lower pass report.
    pub lower_report: PassReport,
    /// Successor tables of the upper graph, per action: `(p successor per p node, d successor
    /// per d node)`, [`NONE`] where inadmissible.
    pub upper_edges: Vec<(Vec<u32>, Vec<u32>)>,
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
                && self.upper_edges[a].1[j] != NONE
        });
        Some(if any {
            Unreachable::NoPathToDestination
        } else {
            Unreachable::NoAdmissibleAction
        })
    }
    /// The certified control law (rounding up).
    pub fn control_law(&self, problem: &Problem) -> ControlLaw {
        ControlLaw::from_parts(
            problem
                .model()
                .actions
                .iter()
                .map(|a| a.action.name.clone())
                .collect(),
            [self.grid.p_nodes.clone(), self.grid.p_nodes.clone()],
            self.grid.d_nodes.clone(),
            Lookup::RoundUp,
            self.policy.clone(),
            self.upper.clone(),
        )
    }
}

/// Per-action successor tables on a grid.
struct Edges {
    duration_s: f64,
    allowed: [bool; 2],
    heading_after: [usize; 2],
    succ_p: Vec<u32>,
    succ_d: Vec<u32>,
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

/// Upper envelope `F_a = sup_{[0, p_a]} f` at every p node.
pub fn upper_envelope(grid: &Grid, am: &ActionModel) -> Vec<f64> {
    let mut out = Vec::with_capacity(grid.n_p());
    let mut run = am.p_map.sup_on(0.0, 0.0);
    for (a, &p) in grid.p_nodes.iter().enumerate() {
        if a > 0 {
            run = run.max(am.p_map.sup_on(grid.p_nodes[a - 1], p));
        }
        out.push(run);
    }
    out
}

/// Lower envelope `G_a = inf_{[p_a, δ]} f` at every p node.
pub fn lower_envelope(grid: &Grid, am: &ActionModel) -> Vec<f64> {
    let n = grid.n_p();
    let mut out = vec![0.0; n];
    let mut run = am.p_map.inf_on(grid.p_nodes[n - 1], grid.p_nodes[n - 1]);
    for a in (0..n).rev() {
        if a + 1 < n {
            run = run.min(am.p_map.inf_on(grid.p_nodes[a], grid.p_nodes[a + 1]));
        }
        out[a] = run;
    }
    out
}

fn build_edges(problem: &Problem, grid: &Grid, up: bool) -> Vec<Edges> {
    let delta = problem.delta();
    problem
        .model()
        .actions
        .iter()
        .map(|am| {
            let env = if up {
                upper_envelope(grid, am)
            } else {
                lower_envelope(grid, am)
            };
            let succ_p = env
                .iter()
                .map(|&f| {
                    let x = f + am.w0;
                    if x > delta {
                        NONE
                    } else {
                        let s = if up { grid.p_up(x) } else { grid.p_down(x) };
                        s.map_or(NONE, |i| i as u32)
                    }
                })
                .collect();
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
                succ_p,
                succ_d: d_successors(grid, am, up),
            }
        })
        .collect()
}

/// Inverse of a successor map as CSR `(offsets, items)`.
fn invert(succ: &[u32], n: usize) -> (Vec<u32>, Vec<u32>) {
    let mut off = vec![0u32; n + 1];
    for &s in succ {
        if s != NONE {
            off[s as usize + 1] += 1;
        }
    }
    for k in 0..n {
        off[k + 1] += off[k];
    }
    let mut fill = off.clone();
    let mut items = vec![0u32; off[n] as usize];
    for (i, &s) in succ.iter().enumerate() {
        if s != NONE {
            items[fill[s as usize] as usize] = i as u32;
            fill[s as usize] += 1;
        }
    }
    (off, items)
}

/// Label-setting on the reversed graph; returns values, policy and report.
fn label_setting(
    n_p: usize,
    n_d: usize,
    edges: &[Edges],
    progress: &mut dyn FnMut(usize, usize),
) -> (Vec<f64>, Vec<u8>, PassReport) {
    let n = 2 * n_p * n_d;
    let mut value = vec![f64::INFINITY; n];
    let mut policy = vec![NO_ACTION; n];
    let mut settled = vec![false; n];
    let inv: Vec<_> = edges
        .iter()
        .map(|e| (invert(&e.succ_p, n_p), invert(&e.succ_d, n_d)))
        .collect();
    // One FIFO queue per distinct duration.
    let mut classes: Vec<f64> = Vec::new();
    let class_of: Vec<usize> = edges
        .iter()
        .map(|e| {
            classes
                .iter()
                .position(|&c| c == e.duration_s)
                .unwrap_or_else(|| {
                    classes.push(e.duration_s);
                    classes.len() - 1
                })
        })
        .collect();
    let mut queues: Vec<VecDeque<(u32, f64, u8)>> = vec![VecDeque::new(); classes.len()];
    let mut relaxed = 0u64;
    let mut finite = 0usize;
    let idx = |h: usize, i: usize, j: usize| (h * n_p + i) * n_d + j;

    let relax = |v: usize,
                 value: &mut Vec<f64>,
                 settled: &Vec<bool>,
                 queues: &mut Vec<VecDeque<(u32, f64, u8)>>,
                 relaxed: &mut u64| {
        let hv = v / (n_p * n_d);
        let iv = (v / n_d) % n_p;
        let jv = v % n_d;
        let dv = value[v];
        for (a, e) in edges.iter().enumerate() {
            let ((po, pi), (d_off, d_items)) = &inv[a];
            let preds_p = &pi[po[iv] as usize..po[iv + 1] as usize];
            let preds_d = &d_items[d_off[jv] as usize..d_off[jv + 1] as usize];
            if preds_p.is_empty() || preds_d.is_empty() {
                continue;
            }
            let cand = dv + e.duration_s;
            for hp in 0..2 {
                if !e.allowed[hp] || e.heading_after[hp] != hv {
                    continue;
                }
                for &ip in preds_p {
                    for &jp in preds_d {
                        if jp == 0 {
                            continue;
                        }
                        let u = idx(hp, ip as usize, jp as usize);
                        *relaxed += 1;
                        if !settled[u] && cand < value[u] {
                            value[u] = cand;
                            queues[class_of[a]].push_back((u as u32, cand, a as u8));
                        }
                    }
                }
            }
        }
    };

    for h in 0..2 {
        for i in 0..n_p {
            let v = idx(h, i, 0);
            value[v] = 0.0;
            settled[v] = true;
            finite += 1;
        }
    }
    for h in 0..2 {
        for i in 0..n_p {
            relax(
                idx(h, i, 0),
                &mut value,
                &settled,
                &mut queues,
                &mut relaxed,
            );
        }
    }
    let report_every = (n / 100).max(1);
    loop {
        let mut best: Option<(usize, f64)> = None;
        for (c, q) in queues.iter().enumerate() {
            if let Some(&(_, t, _)) = q.front()
                && best.is_none_or(|(_, bt)| t < bt)
            {
                best = Some((c, t));
            }
        }
        let Some((c, _)) = best else { break };
        let Some((u, t, a)) = queues[c].pop_front() else {
            break;
        };
        let u = u as usize;
        if settled[u] || t > value[u] {
            continue;
        }
        settled[u] = true;
        policy[u] = a;
        finite += 1;
        if finite % report_every == 0 {
            progress(finite, n);
        }
        relax(u, &mut value, &settled, &mut queues, &mut relaxed);
    }
    progress(n, n);
    let residual = bellman_residual(n_p, n_d, edges, &value);
    (
        value,
        policy,
        PassReport {
            finite_nodes: finite,
            edges_relaxed: relaxed,
            residual,
            termination: Termination::Converged,
        },
    )
}

/// `max |V − min_i (T_i + V(succ_i))|` over nodes off the destination with finite `V`; `∞` if
/// a node's `V` and the operator disagree on finiteness.
fn bellman_residual(n_p: usize, n_d: usize, edges: &[Edges], value: &[f64]) -> f64 {
    let mut res: f64 = 0.0;
    for h in 0..2 {
        for i in 0..n_p {
            for j in 1..n_d {
                let v = value[(h * n_p + i) * n_d + j];
                let mut best = f64::INFINITY;
                for e in edges {
                    if !e.allowed[h] {
                        continue;
                    }
                    let (sp, sd) = (e.succ_p[i], e.succ_d[j]);
                    if sp == NONE || sd == NONE {
                        continue;
                    }
                    let s = (e.heading_after[h] * n_p + sp as usize) * n_d + sd as usize;
                    best = best.min(e.duration_s + value[s]);
                }
                if v.is_finite() != best.is_finite() {
                    return f64::INFINITY;
                }
                if v.is_finite() {
                    res = res.max((v - best).abs());
                }
            }
        }
    }
    res
}

/// Solves for the certified upper bound, its law and the lower bound.
pub fn solve_certified(
    problem: &Problem,
    opts: &SolveOptions,
) -> Result<CertifiedSolution, DpError> {
    solve_certified_with_progress(problem, opts, &mut |_, _| {})
}

/// As [`solve_certified`], calling `progress(settled, total)` now and then (upper pass, then
/// lower pass).
pub fn solve_certified_with_progress(
    problem: &Problem,
    opts: &SolveOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<CertifiedSolution, DpError> {
    let n_d = resolve_n_d(problem, opts.n_d);
    check_size(opts.n_p, n_d)?;
    let grid = Grid::new(problem.delta(), problem.d0_m(), opts.n_p, n_d)?;
    let up_edges = build_edges(problem, &grid, true);
    let (upper, policy, upper_report) = label_setting(opts.n_p, n_d, &up_edges, progress);
    let lo_edges = build_edges(problem, &grid, false);
    let (lower, _, lower_report) = label_setting(opts.n_p, n_d, &lo_edges, progress);
    let sol = CertifiedSolution {
        grid,
        upper,
        lower,
        policy,
        upper_report,
        lower_report,
        upper_edges: up_edges.into_iter().map(|e| (e.succ_p, e.succ_d)).collect(),
    };
    Ok(sol)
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
