//! The algorithm of Section III-C as written, on the signed encoding of Section IV-B.
//!
//! `p ∈ [−δ, δ]` (sign = heading; `p ≥ 0` faces the destination) and `d ∈ [0, d0]` are each
//! discretised into `N` uniform nodes; `V_0 = 0`; each Jacobi sweep computes eq. (17) with
//! bilinear interpolation of `V_n` at `(f_i(p), g_i(d))`, `V(·, d ≤ 0) = 0`, admissibility
//! `|f_i(p)| + w_i0 ≤ δ`, eqs. (22)–(23); it stops when `max |V_{n+1} − V_n| ≤ ε` (Step 4).
//! The robust max is taken at `w = +w_i0`.
//!
//! # Beyond the start
//! The paper states only the range of computation, `0 ≤ d ≤ d0`; it does not say what a
//! backward action from near the start, whose successor `g_i(d) > d0` lies outside that
//! range, is worth. [`BeyondStart`] makes the convention explicit:
//!
//! * [`BeyondStart::Clamp`] (default, the reading that lets the paper's iteration stop): the
//!   successor reuses the value at `d0` (the distance is clamped to the computed range);
//! * [`BeyondStart::Forbid`]: such actions are inadmissible. Near the start with a high `p`
//!   facing the start, the only admissible action is then the rotation, whose successor is
//!   the same node facing the other way, also with a high `p`: those nodes only rotate and
//!   their value grows by `T(rotate)` every sweep, so the iteration never meets `ε` and stops
//!   at its iteration limit.
//!
//! With `Clamp`, the paper's model on the 100 × 100 grid converges (the paper reports 14
//! iterations; [`PaperSolution::report`] has ours).
//!
//! Kept as a baseline and for Fig. 2: interpolation averages the values of better and worse
//! nodes, and starting from `V_0 = 0` the iteration stops once the change per sweep is below
//! `ε` although `V` may still be below the true minimum time, so the result is optimistic and
//! its law carries no guarantee (see `tests/it/dp_paper.rs`).

use super::grid::{check_size, uniform};
use super::law::{ControlLaw, Lookup};
use super::{DpError, Problem, SolverReport, Termination};
use crate::action::Heading;
use serde::{Deserialize, Serialize};

/// d successor: `Some(None)` reaches the destination, `Some(Some(cell))`, `None` leaves.
type DSucc = Option<Option<(usize, f64)>>;

/// What a successor beyond the start (`g_i(d) > d0`) is worth (module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BeyondStart {
    /// The successor reuses the value at `d0` (default).
    #[default]
    Clamp,
    /// The action is inadmissible.
    Forbid,
}

/// The number of iterations the paper reports for its model on the 100 × 100 grid with
/// `ε = 0.1` (Section IV-B).
pub const PAPER_ITERATIONS: usize = 14;

/// Options of the paper's solver.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PaperOptions {
    /// Nodes on `[−δ, δ]` (paper: 100).
    pub n_p: usize,
    /// Nodes on `[0, d0]` (paper: 100).
    pub n_d: usize,
    /// Tolerance `ε` of Step 4 (s; paper: 0.1).
    pub epsilon: f64,
    /// Iteration limit.
    pub max_iterations: usize,
    /// Successors beyond the start (module docs).
    #[serde(default)]
    pub beyond_start: BeyondStart,
}

impl Default for PaperOptions {
    fn default() -> Self {
        Self {
            n_p: 100,
            n_d: 100,
            epsilon: 0.1,
            max_iterations: 10_000,
            beyond_start: BeyondStart::Clamp,
        }
    }
}

/// The paper solver's result on the signed grid.
#[derive(Clone, Debug)]
pub struct PaperSolution {
    /// Signed p nodes.
    pub p_signed: Vec<f64>,
    /// d nodes.
    pub d_nodes: Vec<f64>,
    /// `V[ip * n_d + jd]`.
    pub value: Vec<f64>,
    /// Minimising action per node (`u8::MAX`: none).
    pub policy: Vec<u8>,
    /// Iteration report.
    pub report: SolverReport,
}

fn interp(xs: &[f64], x: f64) -> (usize, f64) {
    let n = xs.len();
    let x = x.clamp(xs[0], xs[n - 1]);
    let k = xs.partition_point(|&v| v <= x).clamp(1, n - 1);
    let t = (x - xs[k - 1]) / (xs[k] - xs[k - 1]);
    (k - 1, t)
}

/// Runs the algorithm of Section III-C.
pub fn solve_paper(problem: &Problem, opts: &PaperOptions) -> Result<PaperSolution, DpError> {
    check_size(opts.n_p, opts.n_d)?;
    let nodes = opts.n_p * opts.n_d;
    let actions = problem.model().actions.len();
    let evaluations = nodes as u128 * actions as u128 * opts.max_iterations as u128;
    if evaluations > super::MAX_PAPER_EVALUATIONS {
        return Err(DpError::PaperTooLarge {
            nodes,
            actions,
            iterations: opts.max_iterations,
            evaluations,
            max: super::MAX_PAPER_EVALUATIONS,
        });
    }
    if !(opts.epsilon.is_finite() && opts.epsilon > 0.0) {
        return Err(DpError::BadParameter {
            field: "epsilon",
            value: opts.epsilon,
            reason: "must be finite and > 0".into(),
        });
    }
    let delta = problem.delta();
    let ps = uniform(-delta, delta, opts.n_p);
    let ds = uniform(0.0, problem.d0_m(), opts.n_d);
    let (np, nd) = (ps.len(), ds.len());
    let acts = &problem.model().actions;
    let p_succ = p_successors(problem, &ps);
    let d_succ = d_successors(problem, &ds, opts.beyond_start);
    let mut v = vec![0.0f64; np * nd];
    let mut next = v.clone();
    let mut policy = vec![u8::MAX; np * nd];
    let mut report = SolverReport {
        iterations: 0,
        residual: f64::INFINITY,
        termination: Termination::MaxIterations,
        finite_nodes: 0,
        edges_relaxed: 0,
    };
    while report.iterations < opts.max_iterations {
        let change = sweep(acts, &p_succ, &d_succ, (np, nd), &v, &mut next, &mut policy);
        std::mem::swap(&mut v, &mut next);
        report.iterations += 1;
        report.edges_relaxed += (np * nd * acts.len()) as u64;
        report.residual = change;
        if change <= opts.epsilon {
            report.termination = Termination::Converged;
            break;
        }
    }
    report.finite_nodes = v.iter().filter(|x| x.is_finite()).count();
    Ok(PaperSolution {
        p_signed: ps,
        d_nodes: ds,
        value: v,
        policy,
        report,
    })
}

/// Per (action, p node): the interpolation cell of the successor in p, or `None` if the
/// action is inadmissible there.
fn p_successors(problem: &Problem, ps: &[f64]) -> Vec<Vec<Option<(usize, f64)>>> {
    let delta = problem.delta();
    let acts = &problem.model().actions;
    acts.iter()
        .map(|am| {
            ps.iter()
                .map(|&p| {
                    let h = if p >= 0.0 {
                        Heading::TowardGoal
                    } else {
                        Heading::TowardStart
                    };
                    if !am.action.allowed(h) {
                        return None;
                    }
                    if !am.admissible_at(p.abs(), delta) {
                        return None;
                    }
                    let mag = am.p_map.eval(p.abs()) + am.w_at(p.abs());
                    let signed = am.action.heading_after(h).sign() * mag;
                    Some(interp(ps, signed))
                })
                .collect()
        })
        .collect()
}

/// Per (action, d node): `Some(None)` reaches the destination, `Some(Some(cell))`, `None`
/// leaves the domain (beyond the start under [`BeyondStart::Forbid`]).
fn d_successors(problem: &Problem, ds: &[f64], beyond: BeyondStart) -> Vec<Vec<DSucc>> {
    let nd = ds.len();
    let tol = 1e-9 * (ds[1] - ds[0]);
    let acts = &problem.model().actions;
    acts.iter()
        .map(|am| {
            ds.iter()
                .map(|&d| {
                    let x = am.g(d);
                    if x <= tol {
                        Some(None)
                    } else if x > ds[nd - 1] + tol && beyond == BeyondStart::Forbid {
                        None
                    } else {
                        Some(Some(interp(ds, x)))
                    }
                })
                .collect()
        })
        .collect()
}

#[allow(clippy::needless_range_loop)] // i, j index V, next, policy and both tables.
/// One Jacobi sweep of eq. (17): `next` and `policy` from `v`; returns `max |V_{n+1} − V_n|`.
fn sweep(
    acts: &[crate::model::ActionModel],
    p_succ: &[Vec<Option<(usize, f64)>>],
    d_succ: &[Vec<DSucc>],
    (np, nd): (usize, usize),
    v: &[f64],
    next: &mut [f64],
    policy: &mut [u8],
) -> f64 {
    let lerp = |a: f64, b: f64, t: f64| {
        if t == 0.0 {
            a
        } else if t == 1.0 {
            b
        } else {
            a + t * (b - a)
        }
    };
    let mut change: f64 = 0.0;
    for i in 0..np {
        for j in 1..nd {
            let mut best = f64::INFINITY;
            let mut arg = u8::MAX;
            for (a, am) in acts.iter().enumerate() {
                let (Some((pi, pt)), Some(dc)) = (p_succ[a][i], d_succ[a][j]) else {
                    continue;
                };
                let succ = match dc {
                    None => 0.0,
                    Some((dj, dt)) => {
                        let at = |ii: usize| lerp(v[ii * nd + dj], v[ii * nd + dj + 1], dt);
                        let lo = at(pi);
                        if pt == 0.0 {
                            lo
                        } else {
                            lerp(lo, at(pi + 1), pt)
                        }
                    }
                };
                let c = am.action.duration_s + succ;
                if c < best {
                    best = c;
                    arg = a as u8;
                }
            }
            let k = i * nd + j;
            next[k] = best;
            policy[k] = arg;
            let old = v[k];
            if best.is_finite() || old.is_finite() {
                let dlt = if best.is_finite() && old.is_finite() {
                    (best - old).abs()
                } else {
                    f64::INFINITY
                };
                change = change.max(dlt);
            }
        }
    }
    change
}

impl PaperSolution {
    /// The paper's law as a [`ControlLaw`] with nearest-node lookup: nodes with `p ≥ 0` serve
    /// the heading towards the destination, nodes with `p < 0` (by magnitude) the other.
    pub fn control_law(&self, problem: &Problem) -> ControlLaw {
        let nd = self.d_nodes.len();
        let mut p_nodes: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
        let mut table = Vec::new();
        let mut values = Vec::new();
        let goal: Vec<usize> = (0..self.p_signed.len())
            .filter(|&i| self.p_signed[i] >= 0.0)
            .collect();
        let mut back: Vec<usize> = (0..self.p_signed.len())
            .filter(|&i| self.p_signed[i] < 0.0)
            .collect();
        back.reverse();
        for (h, idx) in [goal, back].into_iter().enumerate() {
            for i in idx {
                p_nodes[h].push(self.p_signed[i].abs());
                for j in 0..nd {
                    table.push(self.policy[i * nd + j]);
                    values.push(self.value[i * nd + j]);
                }
            }
        }
        ControlLaw::from_parts(
            problem.model().action_names(),
            p_nodes,
            self.d_nodes.clone(),
            Lookup::Nearest,
            table,
            values,
        )
    }

    /// Interpolated `V` at a signed p and d (for reports).
    pub fn value_at(&self, p_signed: f64, d_m: f64) -> f64 {
        let nd = self.d_nodes.len();
        let (i, t) = interp(&self.p_signed, p_signed);
        let (j, u) = interp(&self.d_nodes, d_m);
        let at = |ii: usize| {
            let a = self.value[ii * nd + j];
            let b = self.value[ii * nd + j + 1];
            a + u * (b - a)
        };
        at(i) + t * (at(i + 1) - at(i))
    }
}
