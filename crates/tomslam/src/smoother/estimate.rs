//! What a smoother reports: the current pose, the landmarks, their covariance, an EKF.

use super::{Smoother, SmootherError};
use crate::ekf::{EkfSlam, Jacobians, LandmarkEstimate};
use crate::geometry::Pose2;
use nalgebra::{DMatrix, DVector, Matrix3, Point2, Vector2, Vector3};

impl Smoother {
    /// The newest keyframe's estimate (linearisation point plus step).
    pub(super) fn tip_estimate(&self) -> Vector3<f64> {
        let tip = self.keyframes.len() - 1;
        self.keyframes[tip].lin + self.delta.fixed_rows::<3>(0)
    }

    /// The landmark estimates `[l_1x, l_1y, …]`.
    pub(super) fn landmark_estimates(&self) -> Vec<Point2<f64>> {
        self.landmarks
            .iter()
            .enumerate()
            .map(|(j, l)| l.lin + Vector2::new(self.delta[3 + 2 * j], self.delta[4 + 2 * j]))
            .collect()
    }

    /// The current pose estimate.
    pub fn pose(&self) -> Pose2 {
        let tip = self.tip_estimate();
        if self.pending.steps == 0 {
            Pose2::from_vector(&tip)
        } else {
            Pose2::from_vector(&self.pending.apply(&tip))
        }
    }

    /// The marginal covariance of the current pose (m², m·rad, rad²).
    pub fn pose_covariance(&self) -> Matrix3<f64> {
        let p: Matrix3<f64> = self.cov_cols.fixed_view::<3, 3>(0, 0).into_owned();
        let p = 0.5 * (p + p.transpose());
        if self.pending.steps == 0 {
            p
        } else {
            self.pending.propagate(&self.tip_estimate(), &p).0
        }
    }

    /// Number of mapped landmarks.
    pub fn landmark_count(&self) -> usize {
        self.landmarks.len()
    }

    /// The beacon label of each landmark, in state order.
    pub fn landmark_labels(&self) -> Vec<Option<usize>> {
        self.landmarks.iter().map(|l| Some(l.label)).collect()
    }

    /// The current estimate `[x, y, φ, l_1x, l_1y, …]` (pose now, landmarks).
    pub fn state(&self) -> DVector<f64> {
        let mut x = DVector::zeros(3 + 2 * self.landmarks.len());
        x.fixed_rows_mut::<3>(0).copy_from(&self.pose().to_vector());
        for (j, l) in self.landmark_estimates().iter().enumerate() {
            x[3 + 2 * j] = l.x;
            x[4 + 2 * j] = l.y;
        }
        x
    }

    /// The joint marginal covariance of the current pose and the landmarks, in the order of
    /// [`Smoother::state`]: the inverse of the dense block, its pose rows propagated through
    /// the odometry since the newest keyframe. `O((3 + 2m)³)`.
    pub fn covariance(&self) -> DMatrix<f64> {
        let mut p = self.block.factor().map_or_else(
            || DMatrix::zeros(self.delta.len(), self.delta.len()),
            |c| c.inverse(),
        );
        p = 0.5 * (&p + p.transpose());
        if self.pending.steps > 0 {
            let rr: Matrix3<f64> = p.fixed_view::<3, 3>(0, 0).into_owned();
            let (rr, j) = self.pending.propagate(&self.tip_estimate(), &rr);
            let n = p.nrows();
            if n > 3 {
                let rl = j * p.view((0, 3), (3, n - 3));
                p.view_mut((0, 3), (3, n - 3)).copy_from(&rl);
                p.view_mut((3, 0), (n - 3, 3)).copy_from(&rl.transpose());
            }
            p.fixed_view_mut::<3, 3>(0, 0).copy_from(&rr);
        }
        p
    }

    /// The mapped landmarks with their marginal covariances, in state order.
    pub fn landmarks(&self) -> Vec<LandmarkEstimate> {
        let p = self.covariance();
        self.landmark_estimates()
            .into_iter()
            .enumerate()
            .map(|(j, position)| LandmarkEstimate {
                beacon: Some(self.landmarks[j].label),
                position,
                covariance: p.fixed_view::<2, 2>(3 + 2 * j, 3 + 2 * j).into_owned(),
            })
            .collect()
    }

    /// An EKF holding the smoother's current estimate and joint marginal covariance, with the
    /// Jacobians `jacobians`: what the controllers and the planner predict from.
    ///
    /// # Errors
    /// [`SmootherError::Estimate`] (not expected: the shapes agree by construction).
    pub fn to_ekf(&self, jacobians: Jacobians) -> Result<EkfSlam, SmootherError> {
        Ok(EkfSlam::from_estimate(
            self.state(),
            &self.covariance(),
            self.landmark_labels(),
            jacobians,
        )?)
    }

    /// The smoothed keyframe poses, oldest first (by back-substitution, `O(K·(3 + 2m))`).
    ///
    /// # Errors
    /// [`SmootherError::NotPositiveDefinite`] if a conditional is singular.
    pub fn keyframe_poses(&self) -> Result<Vec<Pose2>, SmootherError> {
        let steps = self.back_substitute()?;
        Ok(self
            .keyframes
            .iter()
            .zip(&steps)
            .map(|(k, d)| Pose2::from_vector(&(k.lin + d)))
            .collect())
    }
}
