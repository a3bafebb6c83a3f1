//! Landmark initialisation (state augmentation) with full cross-covariances.

use super::update::upper;
use super::{EkfSlam, Jacobians};
use crate::world::{inverse_observation, inverse_observation_jacobians, observation};
use nalgebra::{DMatrix, Matrix2, Matrix2x3, Point2, Vector2};

impl EkfSlam {
    /// Appends the landmark `g(x_r, z)` to the state and grows `P` to
    /// `A·blkdiag(P, R)·Aᵀ`, `A = [[I, 0], [G_v, G_z]]` (with `G_v` acting on the robot
    /// columns only), computed blockwise in `O(n)` on top of the copy:
    ///
    /// `P_ll = G_v·P_rr·G_vᵀ + G_z·R·G_zᵀ`, `P_lx = G_v·P_{r,·}` (the new landmark's
    /// correlation with the robot and with every mapped landmark — leaving it out would make
    /// the map over-confident).
    pub(super) fn augment(&mut self, z: &Vector2<f64>, r: &Matrix2<f64>, label: Option<usize>) {
        let (lm, g_v, g_z) = self.augmentation(z, label);
        let n = self.x.len();

        // Read through the upper triangle: during a scan the lower one is stale.
        let p_rx = DMatrix::from_fn(3, n, |a, b| upper(&self.p, a, b)); // 3×n
        let p_lx = g_v * p_rx; // 2×n
        let p_rr = nalgebra::Matrix3::from_fn(|a, b| upper(&self.p, a, b));
        let p_ll = g_v * p_rr * g_v.transpose() + g_z * r * g_z.transpose();
        let p_ll = 0.5 * (p_ll + p_ll.transpose());

        let old = std::mem::replace(&mut self.p, DMatrix::zeros(0, 0));
        let mut p = old.resize(n + 2, n + 2, 0.0);
        p.view_mut((n, 0), (2, n)).copy_from(&p_lx);
        p.view_mut((0, n), (n, 2)).copy_from(&p_lx.transpose());
        p.fixed_view_mut::<2, 2>(n, n).copy_from(&p_ll);
        self.p = p;
        self.push_landmark(lm, label);
    }

    /// The new landmark `g(x_r, z)` from the robot's mean and the Jacobians of `g` at them,
    /// `G_v` (robot) and `G_z` (measurement). The ideal EKF takes the Jacobians at the true
    /// pose and the true beacon's range and bearing from it.
    pub(super) fn augmentation(
        &self,
        z: &Vector2<f64>,
        label: Option<usize>,
    ) -> (Point2<f64>, Matrix2x3<f64>, Matrix2<f64>) {
        let pose = self.pose();
        let lm = inverse_observation(&pose, z);
        let (g_v, g_z) = match (self.jacobians, self.true_observation_point(label)) {
            (Jacobians::Ideal, Some((truth, beacon))) => {
                inverse_observation_jacobians(&truth, &observation(&truth, &beacon))
            }
            _ => inverse_observation_jacobians(&pose, z),
        };
        (lm, g_v, g_z)
    }

    /// Appends the landmark `lm` to the mean and the bookkeeping (label, first estimate);
    /// the caller grows the covariance.
    pub(super) fn push_landmark(&mut self, lm: Point2<f64>, label: Option<usize>) {
        let n = self.x.len();
        let old_x = std::mem::replace(&mut self.x, nalgebra::DVector::zeros(0));
        let mut x = old_x.resize_vertically(n + 2, 0.0);
        x[n] = lm.x;
        x[n + 1] = lm.y;
        self.x = x;
        self.labels.push(label);
        self.first_estimates.push(lm);
    }
}
