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

use super::{ActionModel, FloorRule, Model, PMap};
use crate::action::Motion;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{Dyn, Matrix2, OMatrix, OVector, U2, Vector2};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Largest error bound a data row may hold: `p` is a variance (m², rad²), and a value beyond
/// this is a unit mistake or a diverged filter, which would dominate any fit.
pub const MAX_P: f64 = 1e6;

/// One logged decision step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitRow {
    /// Action name.
    pub action: String,
    /// Error bound before the action.
    pub p_k: f64,
    /// Error bound after the action (CSV column `p_next`, alias `p_k1`).
    #[serde(alias = "p_k1")]
    pub p_next: f64,
}

/// How the regression weighs its rows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Weighting {
    /// Ordinary least squares on the increments: minimises `Σ (α x^β − y)²` (the paper's
    /// nonlinear regression; default).
    #[default]
    Uniform,
    /// Weighted least squares with standard deviation proportional to `p_k`: minimises
    /// `Σ ((α x^β − y) / x)²`, the relative error of each step's prediction.
    Relative,
}

impl Weighting {
    /// The scale each row's residual is multiplied by.
    fn scale(self, x: f64) -> f64 {
        match self {
            Weighting::Uniform => 1.0,
            Weighting::Relative => 1.0 / x,
        }
    }
}

/// The shape of the model-error bound the fit gives each action.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundShape {
    /// `|w| ≤ w_i0`, the paper's eq. (10): `w_i0` by the [`W0Rule`] from `|residual|`.
    #[default]
    Constant,
    /// For the forward actions `w ≤ w_i1 p`: `w_i1` by the [`W0Rule`] from the upward errors
    /// `max(0, p_{k+1} − f(p_k)) / p_k` over the fitted rows, so that the share `q` of them
    /// ends at or under `f(p_k) + w_i1 p_k` (one-sided coverage); `w_i0 = 0`. The backward
    /// actions and the rotation get no bound (`w = 0`): only a forward action can carry `p`
    /// over `δ` (in the collections of `paper` no backward step or rotation from `p ≥ 0.002`
    /// ever raised `p`). A margin that grows with `p`, as SLAM's one-step errors do, placed
    /// where it keeps the law within `δ`.
    ForwardProportional,
    /// No model-error bound (`w = 0`, the paper's `w_i0 = 0`), but an admissibility margin on
    /// the forward actions: admissible at `p` only if `f(p) + m_i p ≤ δ`, with `m_i` from the
    /// same upward errors as [`BoundShape::ForwardProportional`]'s `w_i1`. The value function
    /// is the paper's, on the nominal model; the margin keeps a closed loop that re-decides at
    /// every step within `δ` whenever a step's error stays under `m_i p`.
    ForwardMargin,
}

/// How `w_i0` is taken from the residuals.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum W0Rule {
    /// The largest absolute residual (default).
    MaxAbs,
    /// The given quantile (0..1) of the absolute residuals.
    Quantile(f64),
}

/// Errors of the regression.
#[derive(Debug, Error)]
pub enum FitError {
    /// Too few rows for the two parameters plus an error estimate.
    #[error("action `{action}`: {rows} usable rows; at least 3 are needed to fit α and β")]
    TooFewRows {
        /// Action.
        action: String,
        /// Usable rows.
        rows: usize,
    },
    /// All `p_k` are equal, so `β` is not identifiable.
    #[error("action `{action}`: all p_k equal {p}; vary p_k to identify β")]
    ConstantP {
        /// Action.
        action: String,
        /// The common value.
        p: f64,
    },
    /// A non-finite or negative value.
    #[error(
        "row {row} (action `{action}`): {field} = {value} is not a finite number in [0, {MAX_P}] (an error bound is a variance)"
    )]
    BadRow {
        /// 1-based data row.
        row: usize,
        /// Action.
        action: String,
        /// Column.
        field: &'static str,
        /// Value.
        value: f64,
    },
    /// A data row names an action that is not in the model.
    #[error("row {row}: unknown action `{action}`")]
    UnknownAction {
        /// 1-based data row.
        row: usize,
        /// Action.
        action: String,
    },
    /// Increments of mixed sign that are all zero on one side, or zero everywhere.
    #[error("action `{action}`: increments p_(k+1) − p_k are all zero; no power law to fit")]
    ZeroIncrements {
        /// Action.
        action: String,
    },
    /// The regression did not converge.
    #[error("action `{action}`: Levenberg–Marquardt stopped without converging ({status})")]
    NoConvergence {
        /// Action.
        action: String,
        /// The optimiser's status.
        status: String,
    },
    /// No data rows at all.
    #[error("no transitions to fit: the file has a header but no data rows")]
    NoRows,
    /// The floor below which rows are not fitted is not positive.
    #[error("p floor {0}: must be a finite number > 0 (a power law p^β is not defined at 0)")]
    BadFloor(f64),
    /// Bad quantile.
    #[error("w0 quantile {0} must lie in [0, 1]")]
    BadQuantile(f64),
    /// A log file could not be read as transitions.
    #[error("{}: {reason}", if *row == 0 { "header".to_owned() } else { format!("data row {row} (line {})", row + 1) })]
    BadCsv {
        /// 1-based data row (0: the header).
        row: usize,
        /// What is wrong.
        reason: String,
    },
}

/// The layout of a transition log, detected from its header by [`read_fit_rows`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LogFormat {
    /// One transition per row: `action, p_k, p_next` (or `p_k1`, as `tomslam collect`
    /// writes; extra columns are ignored).
    Transitions,
    /// One decision step per row, as `tomslam simulate` writes `steps.csv`
    /// (`step, time_s, action, d_m, p, heading, …`): consecutive rows give
    /// `(action_k, p_k, p_{k+1})`; a row with an empty action (the final one) starts no
    /// transition.
    Steps,
}

/// Reads transitions `(action, p_k, p_{k+1})` from CSV, detecting the layout from the header
/// ([`LogFormat`]). Short rows, unparsable or non-finite numbers are errors naming the row.
pub fn read_fit_rows<R: std::io::Read>(r: R) -> Result<(Vec<FitRow>, LogFormat), FitError> {
    let bad = |row: usize, reason: String| FitError::BadCsv { row, reason };
    let mut rd = csv::ReaderBuilder::new().flexible(true).from_reader(r);
    let header = rd.headers().map_err(|e| bad(0, e.to_string()))?.clone();
    let col = |name: &str| header.iter().position(|h| h.trim() == name);
    let (format, cols) = match (col("action"), col("p_k"), col("p_next").or(col("p_k1"))) {
        (Some(a), Some(p), Some(q)) => (LogFormat::Transitions, [a, p, q]),
        _ => match (col("step"), col("action"), col("p")) {
            (Some(s), Some(a), Some(p)) => (LogFormat::Steps, [a, p, s]),
            _ => {
                return Err(bad(
                    0,
                    format!(
                        "expected columns action,p_k,p_next (or p_k1), or a steps.csv with \
                         step,action,p; found {}",
                        header.iter().collect::<Vec<_>>().join(",")
                    ),
                ));
            }
        },
    };
    let width = cols.iter().max().map_or(0, |c| c + 1);
    let mut parsed: Vec<(String, f64, f64)> = Vec::new();
    for (k, rec) in rd.records().enumerate() {
        let row = k + 1;
        let rec = rec.map_err(|e| bad(row, e.to_string()))?;
        if rec.len() < width {
            return Err(bad(
                row,
                format!("{} fields, at least {width} expected", rec.len()),
            ));
        }
        let num = |c: usize| -> Result<f64, FitError> {
            let text = rec[c].trim();
            let v: f64 = text
                .parse()
                .map_err(|_| bad(row, format!("{} = `{text}` is not a number", &header[c])))?;
            if !v.is_finite() {
                return Err(bad(row, format!("{} = {v} is not finite", &header[c])));
            }
            Ok(v)
        };
        let action = rec[cols[0]].trim().to_owned();
        let p = num(cols[1])?;
        let third = num(cols[2])?;
        parsed.push((action, p, third));
    }
    let rows = match format {
        LogFormat::Transitions => parsed
            .into_iter()
            .map(|(action, p_k, p_next)| FitRow {
                action,
                p_k,
                p_next,
            })
            .collect(),
        LogFormat::Steps => parsed
            .windows(2)
            .filter(|w| !w[0].0.is_empty() && w[1].2 == w[0].2 + 1.0)
            .map(|w| FitRow {
                action: w[0].0.clone(),
                p_k: w[0].1,
                p_next: w[1].1,
            })
            .collect(),
    };
    Ok((rows, format))
}

/// Result of fitting `y = α x^β`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PowerFit {
    /// α.
    pub alpha: f64,
    /// β.
    pub beta: f64,
    /// Standard errors of (α, β).
    pub std_err: [f64; 2],
    /// 95 % confidence intervals of α and β.
    pub ci95: [[f64; 2]; 2],
    /// Number of rows fitted.
    pub n: usize,
    /// Sum of squared residuals (unweighted, in units of `p²`).
    pub ssr: f64,
    /// Residual standard deviation `sqrt(SSR / (n − 2))` (unweighted).
    pub residual_sd: f64,
    /// Largest absolute residual.
    pub max_abs_residual: f64,
    /// Residuals `α x^β − y`, in row order.
    pub residuals: Vec<f64>,
    /// Function evaluations used by LM.
    pub evaluations: usize,
    /// Why Levenberg–Marquardt stopped (always a success: failures are [`FitError`]s).
    pub termination: FitTermination,
}

/// Why a successful Levenberg–Marquardt fit stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FitTermination {
    /// The residuals are exactly zero (noiseless data).
    ResidualsZero,
    /// The residuals are orthogonal to the Jacobian's columns (gradient tolerance).
    Orthogonal,
    /// The relative change of the cost or of the parameters fell below its tolerance.
    Converged,
}

impl std::fmt::Display for FitTermination {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FitTermination::ResidualsZero => "residuals are zero",
            FitTermination::Orthogonal => "residuals orthogonal to the Jacobian",
            FitTermination::Converged => "converged",
        })
    }
}

struct PowerProblem<'a> {
    x: &'a [f64],
    y: &'a [f64],
    /// Per-row residual scale (the square root of the weight).
    scale: Vec<f64>,
    p: Vector2<f64>,
}

impl PowerProblem<'_> {
    /// Unweighted residuals `α x^β − y`.
    fn raw_residuals(&self) -> Vec<f64> {
        let (a, b) = (self.p[0], self.p[1]);
        self.x
            .iter()
            .zip(self.y)
            .map(|(x, y)| a * x.powf(b) - y)
            .collect()
    }
}

impl LeastSquaresProblem<f64, Dyn, U2> for PowerProblem<'_> {
    type ResidualStorage = nalgebra::VecStorage<f64, Dyn, nalgebra::U1>;
    type JacobianStorage = nalgebra::VecStorage<f64, Dyn, U2>;
    type ParameterStorage = nalgebra::ArrayStorage<f64, 2, 1>;

    fn set_params(&mut self, p: &Vector2<f64>) {
        self.p = *p;
    }
    fn params(&self) -> Vector2<f64> {
        self.p
    }
    fn residuals(&self) -> Option<OVector<f64, Dyn>> {
        Some(OVector::<f64, Dyn>::from_iterator(
            self.x.len(),
            self.raw_residuals()
                .into_iter()
                .zip(&self.scale)
                .map(|(r, s)| r * s),
        ))
    }
    fn jacobian(&self) -> Option<OMatrix<f64, Dyn, U2>> {
        let (a, b) = (self.p[0], self.p[1]);
        let mut j = OMatrix::<f64, Dyn, U2>::zeros(self.x.len());
        for (r, (x, s)) in self.x.iter().zip(&self.scale).enumerate() {
            let xb = x.powf(b);
            j[(r, 0)] = xb * s;
            j[(r, 1)] = a * xb * x.ln() * s;
        }
        Some(j)
    }
}

/// 97.5 % quantile of Student's t with `nu` degrees of freedom (tabulated for `nu ≤ 5`,
/// Cornish–Fisher expansion, A&S 26.7.5, beyond; error < 2e-3, checked against statrs).
pub fn t_quantile_975(nu: usize) -> f64 {
    match nu {
        0 => f64::INFINITY,
        1 => 12.706_204_736_174_7,
        2 => 4.302_652_729_749_46,
        3 => 3.182_446_305_284_263,
        4 => 2.776_445_105_197_793,
        5 => 2.570_581_835_636_314,
        _ => {
            let z: f64 = 1.959_963_984_540_054;
            let n = nu as f64;
            let (z3, z5, z7, z9) = (z.powi(3), z.powi(5), z.powi(7), z.powi(9));
            z + (z3 + z) / (4.0 * n)
                + (5.0 * z5 + 16.0 * z3 + 3.0 * z) / (96.0 * n * n)
                + (3.0 * z7 + 19.0 * z5 + 17.0 * z3 - 15.0 * z) / (384.0 * n.powi(3))
                + (79.0 * z9 + 776.0 * z7 + 1482.0 * z5 - 1920.0 * z3 - 945.0 * z)
                    / (92160.0 * n.powi(4))
        }
    }
}

/// Fits `y = α x^β` (all `x > 0`) by ordinary least squares. `start` overrides the
/// log-linear initial guess.
pub fn fit_power_law(
    action: &str,
    x: &[f64],
    y: &[f64],
    start: Option<(f64, f64)>,
) -> Result<PowerFit, FitError> {
    fit_power_law_weighted(action, x, y, start, Weighting::Uniform)
}

/// [`fit_power_law`] with the rows weighted by `weighting`. The residuals, `ssr`,
/// `residual_sd` and `max_abs_residual` of the result are unweighted (model errors in units
/// of `p`); the standard errors and intervals are those of the weighted problem.
pub fn fit_power_law_weighted(
    action: &str,
    x: &[f64],
    y: &[f64],
    start: Option<(f64, f64)>,
    weighting: Weighting,
) -> Result<PowerFit, FitError> {
    let n = x.len();
    if n < 3 {
        return Err(FitError::TooFewRows {
            action: action.to_owned(),
            rows: n,
        });
    }
    if x.iter().all(|v| *v == x[0]) {
        return Err(FitError::ConstantP {
            action: action.to_owned(),
            p: x[0],
        });
    }
    let start = match start {
        Some(s) => s,
        None => log_linear_start(action, x, y)?,
    };
    let problem = PowerProblem {
        x,
        y,
        scale: x.iter().map(|x| weighting.scale(*x)).collect(),
        p: Vector2::new(start.0, start.1),
    };
    let (problem, report) = LevenbergMarquardt::new()
        .with_ftol(1e-15)
        .with_xtol(1e-15)
        .with_patience(400)
        .minimize(problem);
    let termination = match report.termination {
        TerminationReason::ResidualsZero => FitTermination::ResidualsZero,
        TerminationReason::Orthogonal => FitTermination::Orthogonal,
        TerminationReason::Converged { .. } => FitTermination::Converged,
        other => {
            return Err(FitError::NoConvergence {
                action: action.to_owned(),
                status: format!("{other:?}"),
            });
        }
    };
    let (alpha, beta) = (problem.p[0], problem.p[1]);
    let residuals = problem.raw_residuals();
    let ssr: f64 = residuals.iter().map(|r| r * r).sum();
    let ssr_weighted: f64 = residuals
        .iter()
        .zip(&problem.scale)
        .map(|(r, s)| (r * s).powi(2))
        .sum();
    let dof = n - 2;
    let s2 = ssr_weighted / dof as f64;
    let jac = problem
        .jacobian()
        .unwrap_or_else(|| OMatrix::<f64, Dyn, U2>::zeros(n));
    let jtj: Matrix2<f64> = jac.transpose() * &jac;
    let cov = jtj.try_inverse().unwrap_or(Matrix2::from_element(f64::NAN)) * s2;
    let std_err = [cov[(0, 0)].max(0.0).sqrt(), cov[(1, 1)].max(0.0).sqrt()];
    let t = t_quantile_975(dof);
    Ok(PowerFit {
        alpha,
        beta,
        std_err,
        ci95: [
            [alpha - t * std_err[0], alpha + t * std_err[0]],
            [beta - t * std_err[1], beta + t * std_err[1]],
        ],
        n,
        ssr,
        residual_sd: (ssr / dof as f64).sqrt(),
        max_abs_residual: residuals.iter().fold(0.0, |m, r| m.max(r.abs())),
        residuals,
        evaluations: report.number_of_evaluations,
        termination,
    })
}

fn log_linear_start(action: &str, x: &[f64], y: &[f64]) -> Result<(f64, f64), FitError> {
    let mean: f64 = y.iter().sum::<f64>() / y.len() as f64;
    let sign = if mean >= 0.0 { 1.0 } else { -1.0 };
    let pts: Vec<(f64, f64)> = x
        .iter()
        .zip(y)
        .filter(|(_, y)| **y * sign > 0.0)
        .map(|(x, y)| (x.ln(), (y * sign).ln()))
        .collect();
    if pts.is_empty() {
        return Err(FitError::ZeroIncrements {
            action: action.to_owned(),
        });
    }
    let m = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |(a, b), p| (a + p.0, b + p.1));
    let (mx, my) = (sx / m, sy / m);
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx).powi(2)).sum();
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let beta = if sxx > 0.0 { sxy / sxx } else { 0.5 };
    let alpha = sign * (my - beta * mx).exp();
    Ok((alpha, beta))
}

/// The fit of one action of a model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActionFit {
    /// Action name.
    pub action: String,
    /// Rows given for the action.
    pub rows: usize,
    /// Rows below the floor, not fitted.
    pub rows_below_floor: usize,
    /// The power-law fit, or `None` when the map was kept (identity for zero increments,
    /// or the base model's map when there were no rows).
    pub fit: Option<PowerFit>,
    /// `w_i0` chosen from the residuals.
    pub w0: f64,
    /// `w_i1` chosen from the upward errors relative to `p_k`
    /// ([`BoundShape::ForwardProportional`]).
    #[serde(default)]
    pub w1: f64,
    /// The admissibility margin `m_i` ([`BoundShape::ForwardMargin`]).
    #[serde(default)]
    pub margin: f64,
    /// Share of the action's rows (all of them, below the floor too) inside its bound
    /// ([`coverage`]); `None` without rows.
    #[serde(default)]
    pub coverage: Option<f64>,
    /// The data `(p_k, p_{k+1})` used, for figures.
    pub data: Vec<[f64; 2]>,
}

/// Report of [`fit_model`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FitReport {
    /// Per action, in model order.
    pub actions: Vec<ActionFit>,
}

/// Fits every action of `base` that has rows, keeping its kinematics. Actions without rows keep
/// `base`'s map; rotations, and actions whose increments are all exactly zero, get
/// [`PMap::Identity`] — a rotation with `w_i0` from its observed changes `p_{k+1} − p_k` by
/// `w0_rule`, like the drive actions' residuals.
pub fn fit_model(
    base: &Model,
    rows: &[FitRow],
    p_floor: f64,
    w0_rule: W0Rule,
) -> Result<(Model, FitReport), FitError> {
    let options = FitOptions {
        p_floor,
        w0_rule,
        ..FitOptions::default()
    };
    fit_model_with(base, rows, &options)
}

/// The choices of [`fit_model_with`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FitOptions {
    /// Rows with `p_k` below it are not fitted; the fitted power laws have it as their floor.
    pub p_floor: f64,
    /// How `w_i0` is taken from the residuals.
    pub w0_rule: W0Rule,
    /// How the regression weighs its rows.
    pub weighting: Weighting,
    /// The fitted power laws' rule at the floor.
    pub floor: FloorRule,
    /// The shape of each action's model-error bound.
    pub bound: BoundShape,
}

impl Default for FitOptions {
    /// The paper's: floor 0.0005 with its rule, ordinary least squares, `w_i0` the largest
    /// `|residual|`.
    fn default() -> Self {
        Self {
            p_floor: super::PAPER_P_FLOOR,
            w0_rule: W0Rule::MaxAbs,
            weighting: Weighting::Uniform,
            floor: FloorRule::Paper,
            bound: BoundShape::Constant,
        }
    }
}

/// [`fit_model`] with every choice of [`FitOptions`].
pub fn fit_model_with(
    base: &Model,
    rows: &[FitRow],
    options: &FitOptions,
) -> Result<(Model, FitReport), FitError> {
    let FitOptions {
        p_floor,
        w0_rule,
        weighting,
        floor,
        ..
    } = *options;
    if let W0Rule::Quantile(q) = w0_rule
        && !(0.0..=1.0).contains(&q)
    {
        return Err(FitError::BadQuantile(q));
    }
    if rows.is_empty() {
        return Err(FitError::NoRows);
    }
    if !(p_floor.is_finite() && p_floor > 0.0) {
        return Err(FitError::BadFloor(p_floor));
    }
    let per = rows_per_action(base, rows)?;
    let mut model = base.clone();
    let mut report = FitReport {
        actions: Vec::new(),
    };
    for (i, data) in per.into_iter().enumerate() {
        let name = base.actions[i].action.name.clone();
        let used: Vec<[f64; 2]> = data.iter().copied().filter(|d| d[0] >= p_floor).collect();
        let rows_below_floor = data.len() - used.len();
        let x: Vec<f64> = used.iter().map(|d| d[0]).collect();
        let y: Vec<f64> = used.iter().map(|d| d[1] - d[0]).collect();
        let forward = matches!(base.actions[i].action.motion, Motion::Forward { .. });
        let bound_of = |errors: &[(f64, f64)]| bound_from_errors(errors, options, forward);
        let (fit, (w0, w1, margin), map) = if data.is_empty() {
            let b = &base.actions[i];
            (None, (b.w0, b.w1, b.margin), b.p_map.clone())
        } else if base.actions[i].action.is_rotation() {
            // A rotation keeps |p| (the paper's f_9(p) = −p, Section IV-A); a power law through
            // changes of both signs around zero is not identifiable. Its model errors are the
            // observed changes, every row's (no floor), bounded by the same rule.
            let changes: Vec<(f64, f64)> = data.iter().map(|d| (d[0], d[0] - d[1])).collect();
            (None, bound_of(&changes), PMap::Identity)
        } else if !y.is_empty() && y.iter().all(|v| *v == 0.0) && x.len() >= 3 {
            (None, (0.0, 0.0, 0.0), PMap::Identity)
        } else {
            let f = fit_power_law_weighted(&name, &x, &y, None, weighting)?;
            let errors: Vec<(f64, f64)> =
                x.iter().copied().zip(f.residuals.iter().copied()).collect();
            let map = PMap::PowerLaw {
                alpha: f.alpha,
                beta: f.beta,
                p_floor,
                floor,
            };
            (Some(f), bound_of(&errors), map)
        };
        let action = ActionModel {
            action: base.actions[i].action.clone(),
            p_map: map,
            w0,
            w1,
            margin,
        };
        report.actions.push(ActionFit {
            action: name,
            rows: data.len(),
            rows_below_floor,
            fit,
            w0,
            w1,
            margin,
            coverage: coverage(&action, &data),
            data,
        });
        model.actions[i] = action;
    }
    model.description = format!(
        "fitted from {} rows; base: {}",
        rows.len(),
        base.description
    );
    Ok((model, report))
}

/// The bound `(w_i0, w_i1, m_i)` from model errors `(p_k, r)`, `r = f(p_k) − p_{k+1}` (as the fit's
/// residuals), by the options' rule and shape.
fn bound_from_errors(
    errors: &[(f64, f64)],
    options: &FitOptions,
    forward: bool,
) -> (f64, f64, f64) {
    let upward = || {
        let up: Vec<f64> = errors
            .iter()
            .filter(|e| e.0 >= options.p_floor)
            .map(|e| (-e.1).max(0.0) / e.0)
            .collect();
        choose_w0(&up, options.w0_rule)
    };
    match options.bound {
        BoundShape::Constant => {
            let r: Vec<f64> = errors.iter().map(|e| e.1).collect();
            (choose_w0(&r, options.w0_rule), 0.0, 0.0)
        }
        BoundShape::ForwardProportional if forward => (0.0, upward(), 0.0),
        BoundShape::ForwardMargin if forward => (0.0, 0.0, upward()),
        BoundShape::ForwardProportional | BoundShape::ForwardMargin => (0.0, 0.0, 0.0),
    }
}

/// The rows `(p_k, p_{k+1})` of each action of `base`, in model order; an unknown action or
/// a value that is not an error bound is an error naming the 1-based row.
fn rows_per_action(base: &Model, rows: &[FitRow]) -> Result<Vec<Vec<[f64; 2]>>, FitError> {
    let mut per: Vec<Vec<[f64; 2]>> = vec![Vec::new(); base.actions.len()];
    for (k, r) in rows.iter().enumerate() {
        let row = k + 1;
        let Some(i) = base.action_index(&r.action) else {
            return Err(FitError::UnknownAction {
                row,
                action: r.action.clone(),
            });
        };
        for (field, value) in [("p_k", r.p_k), ("p_next", r.p_next)] {
            if !(value.is_finite() && (0.0..=MAX_P).contains(&value)) {
                return Err(FitError::BadRow {
                    row,
                    action: r.action.clone(),
                    field,
                    value,
                });
            }
        }
        per[i].push([r.p_k, r.p_next]);
    }
    Ok(per)
}

/// The empirical coverage of a bound: the share of `data` rows `(p_k, p_{k+1})` with
/// `|f(p_k) − p_{k+1}| ≤ w0`; `None` for no rows. A bound from [`W0Rule::Quantile`]`(q)`
/// covers about the share `q` of the fitted rows, so the DP's worst case over `|w| ≤ w0`
/// (eq. 16) is not a worst case for the other `1 − q`. The one-sided bounds of
/// [`BoundShape::ForwardProportional`] and [`BoundShape::ForwardMargin`] (an action with
/// `w1 > 0` or a margin) count the rows that end at or under `f(p_k) + w1 p_k + m p_k`.
pub fn coverage(action: &ActionModel, data: &[[f64; 2]]) -> Option<f64> {
    let map = &action.p_map;
    if data.is_empty() {
        return None;
    }
    let one_sided = action.w1 > 0.0 || action.margin > 0.0;
    let inside = data
        .iter()
        // A few ulps of slack: `f(p) − p_next` rounds differently from the fit's residual
        // `α p^β − (p_next − p)`, and the row that set the bound must count as inside.
        .filter(|d| {
            let slack = 8.0 * f64::EPSILON * d[0].abs().max(d[1].abs());
            let bound = action.w_at(d[0]) + action.margin * d[0] + slack;
            let error = d[1] - map.eval(d[0]);
            if one_sided {
                error <= bound
            } else {
                error.abs() <= bound
            }
        })
        .count();
    Some(inside as f64 / data.len() as f64)
}

/// `w_i0` from model errors (residuals of either sign) by `rule`: the largest `|r|`, or the
/// `q`-quantile of `|r|` (the `⌈(n − 1)q⌉`-th smallest); 0 for no residuals.
pub fn choose_w0(residuals: &[f64], rule: W0Rule) -> f64 {
    let mut a: Vec<f64> = residuals.iter().map(|r| r.abs()).collect();
    a.sort_by(f64::total_cmp);
    match rule {
        W0Rule::MaxAbs => a.last().copied().unwrap_or(0.0),
        W0Rule::Quantile(q) => {
            let k = ((a.len() as f64 - 1.0) * q).ceil() as usize;
            a.get(k).copied().unwrap_or(0.0)
        }
    }
}
