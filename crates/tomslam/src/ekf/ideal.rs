//! The truth the ideal EKF ([`Jacobians::Ideal`]) linearises at: the true robot pose, set by
//! the simulation before every prediction and every update, and the true beacon positions.
//!
//! Only the points at which the Jacobians are evaluated change; the state, the covariance,
//! the innovations and the noise models are the filter's own, as for the other variants. A
//! filter that has not been given the truth, or whose truth was cleared (the planner's
//! prediction on a clone), linearises at its estimate like [`Jacobians::Standard`].

use super::{EkfSlam, Jacobians, Truth};
use crate::geometry::Pose2;
use nalgebra::Point2;
use std::sync::Arc;

impl EkfSlam {
    /// Gives the ideal EKF the true robot pose for the next prediction (the pose before the
    /// step) or update (the pose at the scan). Ignored by the other variants.
    pub fn set_true_pose(&mut self, pose: Pose2) {
        self.truth.pose = Some(pose);
    }

    /// Gives the ideal EKF the true beacon positions, indexed like the landmark labels.
    /// Ignored by the other variants.
    pub fn set_true_beacons(&mut self, beacons: Arc<[Point2<f64>]>) {
        self.truth.beacons = Some(beacons);
    }

    /// Forgets the truth: the ideal EKF then linearises at its estimate. A planner predicting
    /// on a clone of the filter calls this, since it has no truth of its own.
    pub fn clear_truth(&mut self) {
        self.truth = Truth::default();
    }

    /// The pose the motion Jacobians are evaluated at, for every variant but first estimates:
    /// the true pose for the ideal EKF (when known), else `estimate`.
    pub(super) fn motion_linearisation(&self, estimate: Pose2) -> Pose2 {
        match (self.jacobians, self.truth.pose) {
            (Jacobians::Ideal, Some(truth)) => truth,
            _ => estimate,
        }
    }

    /// The ideal EKF's linearisation point for an observation of the landmark labelled
    /// `beacon`: the true pose and the true beacon position, when both are known.
    pub(super) fn true_observation_point(
        &self,
        beacon: Option<usize>,
    ) -> Option<(Pose2, Point2<f64>)> {
        let pose = self.truth.pose?;
        let beacons = self.truth.beacons.as_ref()?;
        Some((pose, *beacons.get(beacon?)?))
    }
}
