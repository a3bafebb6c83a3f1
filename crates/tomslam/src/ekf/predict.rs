//! Prediction, eq. (5), touching only the robot rows and columns of `P`.

use super::{EkfSlam, Jacobians};
use crate::geometry::Pose2;
use crate::world::{MotionNoise, motion_jacobians, unicycle};
use nalgebra::{Matrix2, Matrix3, Vector3};

impl EkfSlam {
    /// Prediction step, eq. (5), with the commands `(v, ω)` held for `dt_s`.
    ///
    /// The landmarks are static, so `F_x` of the whole state is `blkdiag(F, I)` and only the
    /// robot rows and columns change, in `O(n)`:
    /// `P_rr ← F·P_rr·Fᵀ + F_u·Σ·F_uᵀ`, `P_rm ← F·P_rm`, `P_mr = P_rmᵀ`, with
    /// `Σ = diag(σ_v², σ_ω²)` from [`MotionNoise::sigmas`]. `F` is [`motion_jacobians`]' at
    /// the updated pose, or with [`Jacobians::FirstEstimates`]
    /// [`first_estimates_motion_jacobian`] of the previous and the new propagated pose; `F_u`
    /// is always taken at the updated pose. The ideal EKF ([`Jacobians::Ideal`]) takes both
    /// at the true pose before the step, when it has been given one.
    pub fn predict(&mut self, v_m_per_s: f64, w_rad_per_s: f64, dt_s: f64, noise: &MotionNoise) {
        let pose = self.pose();
        let (f_at_estimate, f_u) = motion_jacobians(
            &self.motion_linearisation(pose),
            v_m_per_s,
            w_rad_per_s,
            dt_s,
        );
        let (sigma_v, sigma_w) = noise.sigmas(v_m_per_s, w_rad_per_s);
        let sigma = Matrix2::new(sigma_v * sigma_v, 0.0, 0.0, sigma_w * sigma_w);

        let new_pose = unicycle(&pose, v_m_per_s, w_rad_per_s, dt_s);
        let f = match self.jacobians {
            Jacobians::Standard | Jacobians::Ideal => f_at_estimate,
            Jacobians::FirstEstimates => {
                first_estimates_motion_jacobian(&self.propagated_pose, &new_pose)
            }
        };
        self.propagated_pose = new_pose;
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

/// The first-estimates motion Jacobian (Huang, Mourikis & Roumeliotis 2008, eq. 20):
/// `Φ = [[1, 0, −(ŷ_{k+1|k} − ŷ_{k|k−1})], [0, 1, x̂_{k+1|k} − x̂_{k|k−1}], [0, 0, 1]]`, from the
/// robot's propagated pose before the step, `from` (`x̂_{k|k−1}`), and after it, `to`
/// (`x̂_{k+1|k}`).
///
/// The standard Jacobian of the unicycle has the displacement `p̂_{k+1|k} − p̂_{k|k}`
/// (`v·dt·(cos φ̂, sin φ̂)`) from the *updated* pose in its last column; this one has the
/// displacement from the previous *propagated* pose. The two agree on a step without an update
/// in between. With this choice the product of the Jacobians from step `i` to step `j` is
/// `[[I, J·(p̂_{j|j−1} − p̂_{i|i−1})], [0, 1]]` (`J` the 90° rotation), which only depends on
/// the end points: that is what keeps the unobservable global rotation unobservable.
pub fn first_estimates_motion_jacobian(from: &Pose2, to: &Pose2) -> Matrix3<f64> {
    let dx = to.x_m - from.x_m;
    let dy = to.y_m - from.y_m;
    Matrix3::new(1.0, 0.0, -dy, 0.0, 1.0, dx, 0.0, 0.0, 1.0)
}
