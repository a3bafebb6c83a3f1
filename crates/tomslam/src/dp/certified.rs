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

use super::grid::{Grid, check_size, exact_n_d};
use super::law::{ControlLaw, Lookup};
use super::{DpError, Problem, Termination, Unreachable};
use crate::action::Heading;
use crate::model::ActionModel;
use crate::progress::{Progress, Silent};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicUsize, Ordering};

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

/// Per-action successor tables on a grid: p successors are node ranges `lo..=hi`.
struct Edges {
    duration_s: f64,
    allowed: [bool; 2],
    heading_after: [usize; 2],
    succ_lo: Vec<u32>,
    succ_hi: Vec<u32>,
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

/// The image `[inf, sup]` of each upper cell `[p_{a−1}, p_a]` under `f` (node 0: `{0}`).
pub fn upper_cell_images(grid: &Grid, am: &ActionModel) -> Vec<(f64, f64)> {
    (0..grid.n_p())
        .map(|a| {
            let lo = if a == 0 { 0.0 } else { grid.p_nodes[a - 1] };
            let hi = grid.p_nodes[a];
            (am.p_map.inf_on(lo, hi), am.p_map.sup_on(lo, hi))
        })
        .collect()
}

/// The image of each lower cell `[p_a, p_{a+1}]` (last node: `{δ}`).
pub fn lower_cell_images(grid: &Grid, am: &ActionModel) -> Vec<(f64, f64)> {
    let n = grid.n_p();
    (0..n)
        .map(|a| {
            let lo = grid.p_nodes[a];
            let hi = grid.p_nodes[(a + 1).min(n - 1)];
            (am.p_map.inf_on(lo, hi), am.p_map.sup_on(lo, hi))
        })
        .collect()
}

#[inline(never)]
/// `images[a]` are action `a`'s [`upper_cell_images`] or [`lower_cell_images`] (per `up`).
fn build_edges(problem: &Problem, grid: &Grid, up: bool, images: &[Vec<(f64, f64)>]) -> Vec<Edges> {
    let delta = problem.delta();
    problem
        .model()
        .actions
        .iter()
        .zip(images)
        .map(|(am, images)| {
            let mut succ_lo = Vec::with_capacity(images.len());
            let mut succ_hi = Vec::with_capacity(images.len());
            for &(inf, sup) in images {
                let lo = (inf - am.w0).max(0.0);
                let hi = sup + am.w0;
                let range = if up {
                    // Every outcome must keep p <= delta (eq. 14).
                    if hi > delta {
                        None
                    } else {
                        grid.p_up(lo).zip(grid.p_up(hi))
                    }
                } else if inf + am.w0 > delta {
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
fn invert_ranges(lo: &[u32], hi: &[u32], n: usize) -> (Vec<u32>, Vec<u32>) {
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

fn invert(succ: &[u32], n: usize) -> (Vec<u32>, Vec<u32>) {
    invert_ranges(succ, succ, n)
}

/// How an action's several successors combine.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Combine {
    /// Worst successor (upper bound, robust max): Knuth's generalisation of Dijkstra.
    Max,
    /// Best successor (lower bound).
    Min,
}

/// One way a settled node can be the successor of other nodes: under action `action`, from
/// heading `hp` at d node `jp` (all p predecessors of the settled node there at once).
#[derive(Clone, Copy)]
struct Trigger {
    /// Internal index of `(hp, p node 0, jp)`.
    base: u32,
    /// Start of this `(action, hp, jp)` row in the counters (`Max` only).
    counter_base: u32,
    /// Offset of the action's p-predecessor CSR in [`Pass::p_off`].
    p_off_base: u32,
    action: u8,
    /// Duration class (index into the FIFO queues).
    class: u8,
}

/// State of one label-setting pass. Nodes are numbered p-fastest internally,
/// `k = (h · n_d + j) · n_p + i`, so that the predecessors of a node under one action — a
/// run of consecutive p nodes at one d node — are contiguous in memory.
struct Pass {
    n_p: usize,
    n_pd: usize,
    combine: Combine,
    durations: Vec<f64>,
    value: Vec<f64>,
    policy: Vec<u8>,
    /// Knuth's counters (`Max` only), one row of `n_p` per `(action, allowed heading, d node)`:
    /// successors settled so far. Zero-initialised, so untouched rows cost nothing.
    settled: Vec<u16>,
    queues: Vec<VecDeque<(u32, f64)>>,
    relaxed: u64,
    /// CSR over `(heading, d node)` of the triggers of a settled node, in the order
    /// (action, predecessor d node, predecessor heading) — the order of the edges of the
    /// reversed graph, which fixes how ties between equal labels are broken.
    trig_off: Vec<u32>,
    trigs: Vec<Trigger>,
    /// Per action, CSR over p nodes `b` of the p nodes `a` with `lo(a) ≤ b ≤ hi(a)`, each packed
    /// as `a | len(a) << 16` with `len` the size of `a`'s successor range.
    p_off: Vec<u32>,
    p_items: Vec<u32>,
}

impl Pass {
    /// Relaxes every edge into the just-settled node `v`.
    #[inline(always)]
    fn relax(&mut self, v: usize) {
        let n_p = self.n_p;
        let iv = v % n_p;
        let hj = v / n_p;
        let dv = self.value[v];
        let (t0, t1) = (self.trig_off[hj] as usize, self.trig_off[hj + 1] as usize);
        for t in t0..t1 {
            let tr = self.trigs[t];
            let o = tr.p_off_base as usize + iv;
            let (q0, q1) = (self.p_off[o] as usize, self.p_off[o + 1] as usize);
            if q0 == q1 {
                continue;
            }
            self.relaxed += (q1 - q0) as u64;
            let cand = dv + self.durations[tr.class as usize];
            let base = tr.base as usize;
            let cbase = tr.counter_base as usize;
            for q in q0..q1 {
                let item = self.p_items[q];
                let ip = (item & 0xffff) as usize;
                let len = (item >> 16) as u16;
                let u = base + ip;
                if self.combine == Combine::Max && len > 1 {
                    // Available only once its last (largest) successor is settled.
                    let c = &mut self.settled[cbase + ip];
                    *c += 1;
                    if *c < len {
                        continue;
                    }
                }
                // A settled node has value ≤ dv < cand (durations are > 0), so the
                // test also skips settled nodes.
                if cand < self.value[u] {
                    self.value[u] = cand;
                    self.policy[u] = tr.action;
                    self.queues[tr.class as usize].push_back((u as u32, cand));
                }
            }
        }
    }
}

/// Label-setting on the reversed graph; returns values, policy (in the public layout of
/// [`CertifiedSolution::index`]) and report.
fn label_setting(
    n_p: usize,
    n_d: usize,
    edges: &[Edges],
    combine: Combine,
    progress: &mut dyn FnMut(usize, usize),
) -> (Vec<f64>, Vec<u8>, PassReport) {
    let s = settle(n_p, n_d, edges, combine, progress);
    let residual = bellman_residual(n_p, n_d, edges, combine, &s.value, 0..2);
    (
        to_public(&s.value, n_p, n_d),
        to_public(&s.policy, n_p, n_d),
        s.report(residual),
    )
}

/// Values and policy of one pass in the internal layout, before the residual check.
struct Settled {
    value: Vec<f64>,
    policy: Vec<u8>,
    finite: usize,
    relaxed: u64,
}

impl Settled {
    fn report(&self, residual: f64) -> PassReport {
        PassReport {
            finite_nodes: self.finite,
            edges_relaxed: self.relaxed,
            residual,
            termination: Termination::Converged,
        }
    }
}

/// The label-setting itself (see [`label_setting`]).
fn settle(
    n_p: usize,
    n_d: usize,
    edges: &[Edges],
    combine: Combine,
    progress: &mut dyn FnMut(usize, usize),
) -> Settled {
    let n_pd = n_p * n_d;
    let n = 2 * n_pd;
    // One FIFO queue per distinct duration: labels of one class enter in nondecreasing order.
    let mut durations: Vec<f64> = Vec::new();
    let mut class = Vec::with_capacity(edges.len());
    let mut p_off: Vec<u32> = Vec::with_capacity(edges.len() * (n_p + 1));
    let mut p_items: Vec<u32> = Vec::new();
    let mut p_off_base = Vec::with_capacity(edges.len());
    // Per action, for each d node, the d nodes (≥ 1) whose successor it is.
    let mut d_inv = Vec::with_capacity(edges.len());
    for e in edges {
        let c = durations
            .iter()
            .position(|&c| c == e.duration_s)
            .unwrap_or_else(|| {
                durations.push(e.duration_s);
                durations.len() - 1
            });
        class.push(c as u8);
        let (off, items) = invert_ranges(&e.succ_lo, &e.succ_hi, n_p);
        p_off_base.push(p_off.len() as u32);
        let shift = p_items.len() as u32;
        p_off.extend(off.iter().map(|&o| o + shift));
        p_items.extend(items.iter().map(|&a| {
            let len = e.succ_hi[a as usize] - e.succ_lo[a as usize] + 1;
            a | len << 16
        }));
        let mut succ_d = e.succ_d.clone();
        // d node 0 is the destination: never a source.
        succ_d[0] = NONE;
        d_inv.push(invert(&succ_d, n_d));
    }
    // Counter rows: one block of n_pd per (action, allowed heading).
    let mut slot = vec![[u32::MAX; 2]; edges.len()];
    let mut n_slots = 0u32;
    for (s, e) in slot.iter_mut().zip(edges) {
        for (sh, _) in s.iter_mut().zip(e.allowed).filter(|(_, ok)| *ok) {
            *sh = n_slots;
            n_slots += 1;
        }
    }
    let mut trig_off = vec![0u32; 2 * n_d + 1];
    let mut trigs = Vec::new();
    for hv in 0..2 {
        for jv in 0..n_d {
            for (a, e) in edges.iter().enumerate() {
                let (d_off, d_items) = &d_inv[a];
                for &jp in &d_items[d_off[jv] as usize..d_off[jv + 1] as usize] {
                    for hp in (0..2).filter(|&hp| e.allowed[hp] && e.heading_after[hp] == hv) {
                        trigs.push(Trigger {
                            base: ((hp * n_d + jp as usize) * n_p) as u32,
                            counter_base: if combine == Combine::Max {
                                (slot[a][hp] as usize * n_pd + jp as usize * n_p) as u32
                            } else {
                                0
                            },
                            p_off_base: p_off_base[a],
                            action: a as u8,
                            class: class[a],
                        });
                    }
                }
            }
            trig_off[hv * n_d + jv + 1] = trigs.len() as u32;
        }
    }
    let settled = if combine == Combine::Max {
        vec![0u16; n_slots as usize * n_pd]
    } else {
        Vec::new()
    };
    let mut pass = Pass {
        n_p,
        n_pd,
        combine,
        value: vec![f64::INFINITY; n],
        policy: vec![NO_ACTION; n],
        settled,
        queues: vec![VecDeque::new(); durations.len()],
        durations,
        relaxed: 0,
        trig_off,
        trigs,
        p_off,
        p_items,
    };
    let mut finite = 0usize;
    for h in 0..2 {
        for i in 0..n_p {
            pass.value[h * pass.n_pd + i] = 0.0;
        }
    }
    for h in 0..2 {
        for i in 0..n_p {
            finite += 1;
            pass.relax(h * pass.n_pd + i);
        }
    }
    let report_every = (n / 100).max(1);
    let mut next_report = (finite / report_every + 1) * report_every;
    loop {
        let mut best: Option<(usize, f64)> = None;
        for (c, q) in pass.queues.iter().enumerate() {
            if let Some(&(_, t)) = q.front()
                && best.is_none_or(|(_, bt)| t < bt)
            {
                best = Some((c, t));
            }
        }
        let Some((c, _)) = best else { break };
        let Some((u, t)) = pass.queues[c].pop_front() else {
            break;
        };
        let u = u as usize;
        // Each strict improvement pushes once, so the entry is current iff its label is the
        // node's value; stale entries carry a larger label.
        if t > pass.value[u] {
            continue;
        }
        finite += 1;
        if finite == next_report {
            next_report += report_every;
            progress(finite, n);
        }
        pass.relax(u);
    }
    progress(n, n);
    let Pass {
        value,
        mut policy,
        relaxed,
        ..
    } = pass;
    for k in 0..n_p {
        // Destination nodes and unreachable nodes carry no action.
        policy[k] = NO_ACTION;
        policy[n_d * n_p + k] = NO_ACTION;
    }
    Settled {
        value,
        policy,
        finite,
        relaxed,
    }
}

/// From the internal p-fastest layout to `(h · n_p + i) · n_d + j`.
#[inline(never)]
fn to_public<T: Copy + Default>(x: &[T], n_p: usize, n_d: usize) -> Vec<T> {
    let mut out = vec![T::default(); x.len()];
    for h in 0..2 {
        // Blocks of 64 p nodes keep both the reads and the writes in cache.
        for i0 in (0..n_p).step_by(64) {
            let i1 = (i0 + 64).min(n_p);
            for j in 0..n_d {
                let src = &x[(h * n_d + j) * n_p..][..n_p];
                for i in i0..i1 {
                    out[(h * n_p + i) * n_d + j] = src[i];
                }
            }
        }
    }
    out
}

/// `max |V − min_i (T_i + comb_{succ} V(succ))|` over nodes off the destination with finite
/// `V` and heading in `headings` (internal layout); `∞` if a node's `V` and the operator disagree on finiteness.
#[inline(never)]
fn bellman_residual(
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
/// Below this many nodes the passes run one after the other: starting a thread costs about as
/// much as solving a grid this small.
const PARALLEL_MIN_NODES: usize = 2000;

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
    let mut done = 0u64;
    let mut offset = 0u64;
    let mut last_total = 0u64;
    progress.stage("solve", 0);
    let mut progress = |k: usize, n: usize| {
        // Each pass reports (settled, total) from zero; the stage counts both passes.
        let (k, n) = (k as u64, n as u64);
        if last_total == 0 {
            last_total = n;
            progress.stage("solve", 2 * n);
        }
        if k + offset < done {
            offset = done;
        }
        let now = (k + offset).min(2 * last_total);
        progress.advance(now - done);
        done = now;
    };
    let progress = &mut progress;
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
        return Err(DpError::GridTooLarge {
            n_p,
            n_d,
            nodes: 2 * n_p as u128 * n_d as u128,
            max: crate::dp::MAX_NODES,
        });
    }
    // The two passes are independent: the lower one runs on a second thread (the machines
    // have two cores) and reports its progress through an atomic, which this thread forwards
    // once the upper pass is done, so `progress` still sees the upper pass, then the lower.
    // The upper pass is the lighter one, so this thread then checks the lower residual on
    // one heading while the second thread checks the other.
    // Lower cell `a`, `[p_a, p_{a+1}]`, is upper cell `a + 1`: the images (the costly part of
    // the setup) are computed once for both passes.
    let up_images: Vec<Vec<(f64, f64)>> = problem
        .model()
        .actions
        .iter()
        .map(|am| upper_cell_images(&grid, am))
        .collect();
    let lo_images: Vec<Vec<(f64, f64)>> = problem
        .model()
        .actions
        .iter()
        .zip(&up_images)
        .map(|(am, up)| {
            let last = grid.p_nodes[n_p - 1];
            let mut lo = up[1..].to_vec();
            lo.push((am.p_map.inf_on(last, last), am.p_map.sup_on(last, last)));
            lo
        })
        .collect();
    let lower_settled = AtomicUsize::new(0);
    let lower_pass: OnceLock<(Vec<Edges>, Settled)> = OnceLock::new();
    let main_thread = std::thread::current();
    let (up_edges, (upper, policy, upper_report), lower, lower_report) = if 2 * n_p * n_d
        < PARALLEL_MIN_NODES
    {
        let up_edges = build_edges(problem, &grid, true, &up_images);
        let up = label_setting(n_p, n_d, &up_edges, Combine::Max, progress);
        let lo_edges = build_edges(problem, &grid, false, &lo_images);
        let (lower, _, lower_report) = label_setting(n_p, n_d, &lo_edges, Combine::Min, progress);
        (up_edges, up, lower, lower_report)
    } else {
        std::thread::scope(|scope| {
            let second = scope.spawn(|| {
                let lo_edges = build_edges(problem, &grid, false, &lo_images);
                // Waking the main thread costs a system call: it polls instead, and is woken
                // only at the end (an unpark before it parks leaves a token, so none is lost).
                let s = settle(n_p, n_d, &lo_edges, Combine::Min, &mut |k, _| {
                    lower_settled.store(k, Ordering::Relaxed);
                });
                let (lo_edges, s) = lower_pass.get_or_init(|| (lo_edges, s));
                main_thread.unpark();
                bellman_residual(n_p, n_d, lo_edges, Combine::Min, &s.value, 0..1)
            });
            let up_edges = build_edges(problem, &grid, true, &up_images);
            let up = label_setting(n_p, n_d, &up_edges, Combine::Max, progress);
            let n = 2 * n_p * n_d;
            let mut seen = 0;
            let (lo_edges, s) = loop {
                if let Some(done) = lower_pass.get() {
                    break done;
                }
                let k = lower_settled.load(Ordering::Relaxed);
                if k != seen {
                    seen = k;
                    progress(k, n);
                }
                std::thread::park_timeout(std::time::Duration::from_millis(10));
            };
            progress(n, n);
            let r1 = bellman_residual(n_p, n_d, lo_edges, Combine::Min, &s.value, 1..2);
            let lower = to_public(&s.value, n_p, n_d);
            let r0 = second.join().expect("lower pass panicked");
            (up_edges, up, lower, s.report(r0.max(r1)))
        })
    };
    let sol = CertifiedSolution {
        grid,
        upper,
        lower,
        policy,
        upper_report,
        lower_report,
        upper_edges: up_edges
            .into_iter()
            .map(|e| (e.succ_lo, e.succ_hi, e.succ_d))
            .collect(),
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
