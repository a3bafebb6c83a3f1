//! A filter built from an estimate and its covariance, as another SLAM back end hands them
//! over (the smoother, [`crate::smoother`], to the covariance planner and the controllers).

use super::{EkfSlam, Jacobians};
use crate::geometry::Pose2;
use nalgebra::{DMatrix, DVector, Point2, Vector3};

/// Why [`EkfSlam::from_estimate`] refused an estimate.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EstimateError {
    /// The state, the covariance and the labels do not describe the same map.
    #[error(
        "estimate of {labels} landmarks: the state has {state} entries and the covariance is {rows}×{cols}, expected {expected} and {expected}×{expected}"
    )]
    Shape {
        /// Landmark labels given.
        labels: usize,
        /// Entries of the state.
        state: usize,
        /// Rows of the covariance.
        rows: usize,
        /// Columns of the covariance.
        cols: usize,
        /// `3 + 2·labels`.
        expected: usize,
    },
}

impl EkfSlam {
    /// A filter whose state is `state` (`[x, y, φ, l_1x, l_1y, …]`), its covariance
    /// `covariance` (symmetrised) and its landmarks labelled `labels` (by beacon index, as
    /// with known-identity association), with the Jacobians `jacobians`. A first-estimates
    /// filter takes the given landmark positions and pose as its first estimates.
    ///
    /// # Errors
    /// [`EstimateError::Shape`] if the state is not `3 + 2·labels` long or the covariance not
    /// square of that size.
    pub fn from_estimate(
        state: DVector<f64>,
        covariance: &DMatrix<f64>,
        labels: Vec<Option<usize>>,
        jacobians: Jacobians,
    ) -> Result<Self, EstimateError> {
        let expected = 3 + 2 * labels.len();
        if state.len() != expected
            || covariance.nrows() != expected
            || covariance.ncols() != expected
        {
            return Err(EstimateError::Shape {
                labels: labels.len(),
                state: state.len(),
                rows: covariance.nrows(),
                cols: covariance.ncols(),
                expected,
            });
        }
        let pose = Pose2::from_vector(&Vector3::new(state[0], state[1], state[2]));
        let mut ekf = Self::with_jacobians(pose, nalgebra::Matrix3::zeros(), jacobians);
        ekf.x = state;
        ekf.x[2] = pose.heading_rad;
        ekf.p = 0.5 * (covariance + covariance.transpose());
        ekf.first_estimates = (0..labels.len())
            .map(|j| Point2::new(ekf.x[3 + 2 * j], ekf.x[4 + 2 * j]))
            .collect();
        ekf.by_beacon = labels
            .iter()
            .enumerate()
            .filter_map(|(j, l)| l.map(|b| (b, j)))
            .collect();
        ekf.labels = labels;
        Ok(ekf)
    }
}
