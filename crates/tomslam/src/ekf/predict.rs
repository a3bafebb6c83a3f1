//! Prediction, eq. (5), touching only the robot rows and columns of `P`.

use super::EkfSlam;
use crate::world::{MotionNoise, motion_jacobians, unicycle};
use nalgebra::{Matrix2, Vector3};

impl EkfSlam {
    /// Prediction step, eq. (5), with the commands `(v, ω)` held for `dt_s`.
    ///
    /// The landmarks are static, so `F_x` of the whole state is `blkdiag(F, I)` and only the
    /// robot rows and columns change, in `O(n)`:
    /// `P_rr ← F·P_rr·Fᵀ + F_u·Σ·F_uᵀ`, `P_rm ← F·P_rm`, `P_mr = P_rmᵀ`, with
    /// `Σ = diag(σ_v², σ_ω²)` from [`MotionNoise::sigmas`].
    pub fn predict(&mut self, v_m_per_s: f64, w_rad_per_s: f64, dt_s: f64, noise: &MotionNoise) {
        let pose = self.pose();
        let (f, f_u) = motion_jacobians(&pose, v_m_per_s, w_rad_per_s, dt_s);
        let (sigma_v, sigma_w) = noise.sigmas(v_m_per_s, w_rad_per_s);
        let sigma = Matrix2::new(sigma_v * sigma_v, 0.0, 0.0, sigma_w * sigma_w);

        let new_pose = unicycle(&pose, v_m_per_s, w_rad_per_s, dt_s);
        self.x
            .fixed_rows_mut::<3>(0)
            .copy_from(&new_pose.to_vector());

        let p_rr = self.p.fixed_view::<3, 3>(0, 0).into_owned();
        let mut new_rr = f * p_rr * f.transpose() + f_u * sigma * f_u.transpose();
        new_rr = 0.5 * (new_rr + new_rr.transpose());
        self.p.fixed_view_mut::<3, 3>(0, 0).copy_from(&new_rr);

        let n = self.p.nrows();
        for j in 3..n {
            let col: Vector3<f64> = self.p.fixed_view::<3, 1>(0, j).into_owned();
            let new_col = f * col;
            self.p.fixed_view_mut::<3, 1>(0, j).copy_from(&new_col);
            for i in 0..3 {
                self.p[(j, i)] = new_col[i];
            }
        }
    }
}
