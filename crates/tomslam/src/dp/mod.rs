//! Minimal-time dynamic programming under the error-bound constraint (paper Section III-B/C).
//!
//! State: heading (facing the destination or the start), error-bound magnitude
//! `p ∈ [0, δ]` and distance `d ∈ [0, d0]`. The value `V(h, p, d)` is the least worst-case time
//! to reach `d ≤ 0` with `p_k ≤ δ` at every step (eq. 12), and satisfies the DP equation (16)
//!
//! `V(h,p,d) = min_{i ∈ U(h,p,d)} max_{|w| ≤ w_i0} T_i + V(h_i(h), f_i(p) + w, g_i(d))`,
//!
//! with `U` the actions allowed by the heading (eqs. 22–23) whose every outcome keeps
//! `p ≤ δ` (eq. 14) and `d ≤ d0` (the computation domain of Section III-C).
//!
//! * [`certified`] — upper and lower bounds on `V` by label-setting on rounded-up and
//!   rounded-down grids; the default solver.
//! * [`paper`] — the algorithm of Section III-C as written (signed p, bilinear interpolation,
//!   Jacobi value iteration from `V0 = 0`); a baseline for Fig. 2.
//! * [`oracle`] — exact minimum time over the continuous state for deterministic models.
//! * [`rollout`] — runs a control law on the continuous model.
//! * [`law`] — [`ControlLaw`], the lookup table used in the closed loop.

pub mod certified;
pub mod grid;
pub mod law;
pub mod oracle;
pub mod paper;
pub mod rollout;
pub mod summary;

pub use certified::{CertifiedSolution, SolveOptions, solve_certified};
pub use law::{ControlLaw, Lookup};

use crate::action::Heading;
use crate::model::{Model, ModelError, PMap};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Largest number of grid nodes (both headings) a solve accepts: 2²⁴ ≈ 16.8 M nodes, about
/// 0.6 GiB for the certified solver (values, policies and counters of both passes). The
/// benchmark's 4000 × 1000 grid has 8 M.
pub const MAX_NODES: usize = 1 << 24;

/// Largest amount of work the paper's value iteration accepts: nodes × actions × iterations
/// (Bellman evaluations), about ten seconds on one core.
pub const MAX_PAPER_EVALUATIONS: u128 = 2_000_000_000;

/// A continuous state.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct State {
    /// Which way the robot faces.
    pub heading: Heading,
    /// Error-bound magnitude.
    pub p: f64,
    /// Distance to the destination (m).
    pub d_m: f64,
}

/// Why an iterative solve stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// Converged: label-setting exhausted its queue (zero residual), or value iteration met
    /// its tolerance.
    Converged,
    /// Stopped at the iteration limit.
    MaxIterations,
}

/// What a solver did and why it stopped: the one report type of the certified and the paper
/// solver.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolverReport {
    /// Sweeps over the grid: value iteration's Step 3 count; 1 for a label-setting pass, which
    /// settles every node once.
    pub iterations: usize,
    /// The largest Bellman residual over finite nodes: recomputed after a label-setting pass
    /// (zero by construction), `max |V_{n+1} − V_n|` of the last sweep for value iteration.
    pub residual: f64,
    /// Why it stopped.
    pub termination: Termination,
    /// Nodes with a finite value.
    pub finite_nodes: usize,
    /// Edges relaxed (label-setting) or Bellman evaluations (value iteration).
    pub edges_relaxed: u64,
}

/// Why a state has infinite value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Unreachable {
    /// Every action would break `p ≤ δ` or leave `d ≤ d0`.
    NoAdmissibleAction,
    /// Some actions are admissible but none leads to the destination.
    NoPathToDestination,
}

impl std::fmt::Display for Unreachable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Unreachable::NoAdmissibleAction => {
                "every action would break p ≤ δ or leave d ≤ d0 (raise δ or lower the growth rates)"
            }
            Unreachable::NoPathToDestination => {
                "some actions keep p ≤ δ but none leads to the destination (raise δ, or add slower or backward actions)"
            }
        })
    }
}

impl std::fmt::Display for Termination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Termination::Converged => "converged",
            Termination::MaxIterations => "stopped at the iteration limit",
        })
    }
}

/// `x` as `Display` writes it, or in scientific notation when that is long (1e300 has 301
/// digits).
fn brief(x: f64) -> String {
    let s = x.to_string();
    if s.len() > 24 { format!("{x:e}") } else { s }
}

/// Errors of the DP layer.
#[derive(Debug, Error)]
pub enum DpError {
    /// The model is invalid.
    #[error(transparent)]
    Model(#[from] ModelError),
    /// The parts of a control law do not fit together.
    #[error("control law: {reason}")]
    BadLaw {
        /// Which part does not fit.
        reason: String,
    },
    /// A problem parameter is out of range.
    #[error("{field} = {}: {reason}", brief(*value))]
    BadParameter {
        /// Parameter.
        field: &'static str,
        /// Value.
        value: f64,
        /// What is required.
        reason: String,
    },
    /// A grid dimension is below 2.
    #[error("{field} = {value}: a grid needs at least 2 nodes per axis")]
    GridTooSmall {
        /// `n_p` or `n_d`.
        field: &'static str,
        /// Value.
        value: usize,
    },
    /// A grid is too large to allocate.
    #[error(
        "grid n_p = {n_p} × n_d = {n_d} × 2 headings = {nodes} nodes is more than the limit of {max} nodes (tomslam::dp::MAX_NODES); lower n_p or n_d (or d0)"
    )]
    GridTooLarge {
        /// `n_p`.
        n_p: usize,
        /// `n_d`.
        n_d: usize,
        /// Nodes requested.
        nodes: u128,
        /// Limit.
        max: usize,
    },
    /// More p nodes than the certified solver's 16-bit counters can index.
    #[error(
        "n_p = {n_p} p nodes (with the nodes added at map floors) is more than the certified solver's limit of {max}; lower n_p"
    )]
    TooManyPNodes {
        /// p nodes requested (after floor nodes).
        n_p: usize,
        /// The limit.
        max: usize,
    },
    /// The paper solver would run too long.
    #[error(
        "value iteration on {nodes} nodes × {actions} actions × up to {iterations} sweeps is {evaluations} Bellman evaluations, more than the limit of {max} (tomslam::dp::MAX_PAPER_EVALUATIONS, about ten seconds); lower n_p or n_d"
    )]
    PaperTooLarge {
        /// Grid nodes.
        nodes: usize,
        /// Actions.
        actions: usize,
        /// Iteration limit.
        iterations: usize,
        /// Their product.
        evaluations: u128,
        /// The limit.
        max: u128,
    },
    /// The start cannot reach the destination on any law (rigorous lower bound is infinite).
    #[error(
        "start (facing {heading}, p0 = {p0}, d0 = {d0_m} m) cannot reach the destination with δ = {delta}: {reason}"
    )]
    UnreachableStart {
        /// Start heading.
        heading: Heading,
        /// Start error bound.
        p0: f64,
        /// Start distance.
        d0_m: f64,
        /// δ.
        delta: f64,
        /// Why.
        reason: Unreachable,
    },
    /// The start may be reachable, but not with a law certified on this grid.
    #[error(
        "start (p0 = {p0}, d0 = {d0_m} m, δ = {delta}) has no certified law on the {n_p}×{n_d} grid (lower bound {lower} s); refine n_p"
    )]
    NotCertified {
        /// Start error bound.
        p0: f64,
        /// Start distance.
        d0_m: f64,
        /// δ.
        delta: f64,
        /// Grid.
        n_p: usize,
        /// Grid.
        n_d: usize,
        /// The finite lower bound.
        lower: f64,
    },
    /// The solver's second thread stopped abnormally (a bug: please report it).
    #[error("the certified solver's lower-bound thread stopped abnormally")]
    SolverThread,
    /// The oracle needs `w_i0 = w_i1 = 0` for every action.
    #[error(
        "the exact oracle needs a deterministic model; action `{action}` has a model-error bound (w0 = {w0}, w1 = {w1})"
    )]
    NotDeterministic {
        /// Action.
        action: String,
        /// Its `w0`.
        w0: f64,
        /// Its `w1`.
        w1: f64,
    },
    /// The oracle's label budget ran out.
    #[error("exact search stopped after {labels} labels without reaching the destination")]
    OracleBudget {
        /// Labels settled.
        labels: usize,
    },
    /// A control-law table could not be read.
    #[error("control-law table, line {line}: {reason}")]
    BadTable {
        /// 1-based line (0 when not line-specific).
        line: usize,
        /// What is wrong.
        reason: String,
    },
}

/// A validated problem: model, `δ`, `d0`, `p0` (eq. 24 for the paper).
#[derive(Clone, Debug, PartialEq)]
pub struct Problem {
    model: Model,
    delta: f64,
    d0_m: f64,
    p0: f64,
}

impl Problem {
    /// Validates the model and the parameters: `δ > 0`, `d0 > 0`, `0 ≤ p0 ≤ δ`, all finite,
    /// tabulated maps covering `[0, δ]`.
    pub fn new(model: Model, delta: f64, d0_m: f64, p0: f64) -> Result<Self, DpError> {
        model.validate()?;
        let bad = |field, value, reason: &str| DpError::BadParameter {
            field,
            value,
            reason: reason.to_owned(),
        };
        if !(delta.is_finite() && delta > 0.0) {
            return Err(bad("delta", delta, "must be finite and > 0"));
        }
        // The largest p a model is fitted over, and the longest path a scenario may have.
        if delta > 1.0e6 {
            return Err(bad("delta", delta, "must be at most 1e6 (the range of p)"));
        }
        if !(d0_m.is_finite() && d0_m > 0.0) {
            return Err(bad("d0", d0_m, "must be finite and > 0 (m)"));
        }
        if d0_m > 1.0e5 {
            return Err(bad("d0", d0_m, "must be at most 1e5 m (100 km)"));
        }
        if !(p0.is_finite() && p0 >= 0.0) {
            return Err(bad("p0", p0, "must be finite and >= 0"));
        }
        if p0 > delta {
            return Err(bad(
                "p0",
                p0,
                &format!("exceeds delta = {delta}; the start already violates p <= delta"),
            ));
        }
        for a in &model.actions {
            if let PMap::Tabulated { points } = &a.p_map
                && points.last().is_some_and(|q| q[0] < delta)
            {
                return Err(DpError::Model(ModelError::BadTable {
                    action: a.action.name.clone(),
                    reason: format!(
                        "must cover [0, δ = {delta}]; last p is {}",
                        points[points.len() - 1][0]
                    ),
                }));
            }
        }
        Ok(Self {
            model,
            delta,
            d0_m,
            p0,
        })
    }

    /// Uses the model's stored defaults, each overridable.
    pub fn from_model(
        model: Model,
        delta: Option<f64>,
        d0_m: Option<f64>,
        p0: Option<f64>,
    ) -> Result<Self, DpError> {
        let def = model.problem;
        let pick = |o: Option<f64>, f: fn(&crate::model::ProblemDefaults) -> f64, name| {
            o.or(def.as_ref().map(f)).ok_or(DpError::BadParameter {
                field: name,
                value: f64::NAN,
                reason: "not given and the model stores no default".into(),
            })
        };
        let delta = pick(delta, |d| d.delta, "delta")?;
        let d0 = pick(d0_m, |d| d.d0_m, "d0")?;
        let p0 = pick(p0, |d| d.p0, "p0")?;
        Self::new(model, delta, d0, p0)
    }

    /// The model.
    pub fn model(&self) -> &Model {
        &self.model
    }
    /// `δ`.
    pub fn delta(&self) -> f64 {
        self.delta
    }
    /// `d0` (m).
    pub fn d0_m(&self) -> f64 {
        self.d0_m
    }
    /// `p0`.
    pub fn p0(&self) -> f64 {
        self.p0
    }
    /// The start state: facing the destination, `p0`, `d0`.
    pub fn start(&self) -> State {
        State {
            heading: Heading::TowardGoal,
            p: self.p0,
            d_m: self.d0_m,
        }
    }
}
