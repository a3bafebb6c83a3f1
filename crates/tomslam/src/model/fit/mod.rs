//! Fitting the power law `p_{k+1} = p_k + α p_k^β` to logged error bounds (Section III-A).
//!
//! Per action, the increments `y = p_{k+1} − p_k` are regressed on `x = p_k` with the model
//! `y = α x^β` by Levenberg–Marquardt (`levenberg-marquardt` crate), started from the
//! log-linear least-squares fit `ln|y| = ln|α| + β ln x`. The regression is ordinary least
//! squares ([`Weighting::Uniform`], the paper's) or weighted least squares with each residual
//! divided by `x` ([`Weighting::Relative`]): SLAM's one-step model errors have a spread that
//! grows with `p`, so ordinary least squares lets the rows at high `p` set the curve, and the
//! relative weighting fits every part of `[floor, δ]` to the same relative accuracy. Standard
//! errors come from `s² (JᵀJ)⁻¹` of the weighted problem with `s² = SSR_w / (n − 2)`; 95 %
//! intervals use Student's t with `n − 2` degrees of freedom. The model-error bound `w_i0` of eq. (10) is the largest absolute residual, or a
//! chosen quantile of the absolute residuals; its empirical [`coverage`] (the share of the
//! action's rows inside `f(p_k) ± w_i0`) is reported beside it. Rows with `p_k` below the floor
//! are left to the floor rule and not fitted. Rotations are the identity (`f_9`), their
//! `w_i0` taken from the observed changes by the same rule.

mod bounds;
mod error;
mod model_fit;
mod power_law;
mod rows;

pub use bounds::{BoundShape, W0Rule, choose_w0, coverage};
pub use error::FitError;
pub use model_fit::{ActionFit, FitOptions, FitReport, fit_model, fit_model_with};
pub use power_law::{
    FitTermination, PowerFit, Weighting, fit_power_law, fit_power_law_weighted, t_quantile_975,
};
pub use rows::{FitRow, LogFormat, read_fit_rows};

/// Largest error bound a data row may hold: `p` is a variance (m², rad²), and a value beyond
/// this is a unit mistake or a diverged filter, which would dominate any fit.
pub const MAX_P: f64 = 1e6;
