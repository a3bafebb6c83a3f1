//! The power-law regression `y = α x^β` by Levenberg–Marquardt, its weighting and its result.

use super::FitError;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt, TerminationReason};
use nalgebra::{Dyn, Matrix2, OMatrix, OVector, U2, Vector2};
use serde::{Deserialize, Serialize};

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
