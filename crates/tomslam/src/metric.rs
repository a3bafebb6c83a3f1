//! The error bound `p` of the paper (Section II-C, Remark 2.1).
//!
//! The paper's choice in its example (Section IV-A) is the largest diagonal entry of the
//! robot-pose block `P_rr`; Remark 2.1 lists alternatives, all available here.

use nalgebra::{DMatrix, Matrix3};
use serde::{Deserialize, Serialize};

/// How the scalar error bound `p` is computed from the SLAM covariance.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorMetric {
    /// Largest diagonal entry of `P_rr` (the paper's choice, default). Mixed units: m² for
    /// x and y, rad² for the heading.
    #[default]
    MaxDiagPoseCov,
    /// Trace of `P_rr`.
    TracePoseCov,
    /// Largest diagonal entry of the whole covariance `P` (robot and landmarks).
    MaxDiagFullCov,
    /// Determinant of `P_rr`.
    DetPoseCov,
}

impl std::fmt::Display for ErrorMetric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ErrorMetric::MaxDiagPoseCov => "largest diagonal entry of P_rr",
            ErrorMetric::TracePoseCov => "trace of P_rr",
            ErrorMetric::MaxDiagFullCov => "largest diagonal entry of P",
            ErrorMetric::DetPoseCov => "determinant of P_rr",
        })
    }
}

impl ErrorMetric {
    /// Evaluates the metric on the full SLAM covariance (robot pose in the first three rows).
    pub fn eval(self, p_full: &DMatrix<f64>) -> f64 {
        match self {
            ErrorMetric::MaxDiagFullCov => p_full.diagonal().iter().copied().fold(0.0, f64::max),
            _ => {
                let p_rr: Matrix3<f64> = p_full.fixed_view::<3, 3>(0, 0).into_owned();
                self.eval_pose(&p_rr)
            }
        }
    }

    /// Evaluates a pose-only metric on `P_rr`. For [`ErrorMetric::MaxDiagFullCov`] this is
    /// the pose part only; use [`ErrorMetric::eval`] with the full covariance instead.
    pub fn eval_pose(self, p_rr: &Matrix3<f64>) -> f64 {
        match self {
            ErrorMetric::MaxDiagPoseCov | ErrorMetric::MaxDiagFullCov => {
                p_rr[(0, 0)].max(p_rr[(1, 1)]).max(p_rr[(2, 2)])
            }
            ErrorMetric::TracePoseCov => p_rr.trace(),
            ErrorMetric::DetPoseCov => p_rr.determinant(),
        }
    }
}
