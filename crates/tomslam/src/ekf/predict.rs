//! Prediction, eq. (5), touching only the robot rows and columns of `P`.

use super::update::upper;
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
    ///
    /// This is [`EkfSlam::predict_steps`] with one step.
    pub fn predict(&mut self, v_m_per_s: f64, w_rad_per_s: f64, dt_s: f64, noise: &MotionNoise) {
        self.predict_steps(&[(v_m_per_s, w_rad_per_s, dt_s)], noise);
    }

    /// Several prediction steps `(v, ω, dt)` in a row, the same recursion as calling
    /// [`EkfSlam::predict`] once per step, evaluated in another order.
    ///
    /// Per step the mean, the Jacobians `F_k`, `F_u,k` and the robot block
    /// `P_rr ← F_k·P_rr·F_kᵀ + F_u,k·Σ_k·F_u,kᵀ` are exactly those of [`EkfSlam::predict`]
    /// (same expressions, same order, so `P_rr` and the mean come out bit for bit the same).
    /// The robot–map block, `P_rm ← F_k·P_rm` per step, is linear in `P_rm`, so it is applied
    /// once as `P_rm ← F_c·P_rm` with `F_c = F_k⋯F_1`: one `O(n)` pass over the robot rows
    /// instead of one per step (equal to the per-step result up to rounding, about `1e-16`
    /// relative per step). The ideal EKF's true pose, when given, is used at every step, as
    /// by repeated [`EkfSlam::predict`] calls without a new one in between.
    pub fn predict_steps(&mut self, steps: &[(f64, f64, f64)], noise: &MotionNoise) {
        let mut next = steps.iter().copied();
        self.predict_steps_with(
            steps.len(),
            noise,
            |_| next.next().unwrap_or((0.0, 0.0, 0.0)),
            true,
        );
    }

    /// [`EkfSlam::predict_steps`] with each step's `(v, ω, dt)` chosen by `control` from the
    /// mean pose before it (the pose [`EkfSlam::pose`] returns then), as a path-following
    /// loop steers. With `mirror` false only the upper triangle of `P` is written (the lower
    /// one of the robot–map block goes stale, as inside [`EkfSlam::update`]; see
    /// [`EkfSlam::mirror_covariance`]).
    pub(crate) fn predict_steps_with(
        &mut self,
        count: usize,
        noise: &MotionNoise,
        mut control: impl FnMut(&Pose2) -> (f64, f64, f64),
        mirror: bool,
    ) {
        if count == 0 {
            return;
        }
        // Read through the upper triangle: the lower one may be stale (see `mirror`).
        let p_rr = Matrix3::from_fn(|a, b| upper(&self.p, a, b));
        let (p_rr, f_c) = self.propagate(count, noise, &mut control, p_rr);
        self.p.fixed_view_mut::<3, 3>(0, 0).copy_from(&p_rr);
        if let Some(f_c) = f_c {
            self.apply_to_robot_rows(&f_c, mirror);
        }
    }

    /// `P_rm ← F_c·P_rm` on the robot rows of the robot–map block (and its mirror, with
    /// `mirror`): the composed prediction's action on the cross-covariances.
    pub(super) fn apply_to_robot_rows(&mut self, f_c: &Matrix3<f64>, mirror: bool) {
        let n = self.p.nrows();
        for j in 3..n {
            let col: Vector3<f64> = self.p.fixed_view::<3, 1>(0, j).into_owned();
            let new_col = f_c * col;
            self.p.fixed_view_mut::<3, 1>(0, j).copy_from(&new_col);
            if mirror {
                for i in 0..3 {
                    self.p[(j, i)] = new_col[i];
                }
            }
        }
    }

    /// The mean and the robot block over `count` steps chosen by `control`: per step the
    /// mean moves by the unicycle, the Jacobians `F_k`, `F_u,k` are taken as
    /// [`EkfSlam::predict`] says, and `p_rr ← F_k·p_rr·F_kᵀ + F_u,k·Σ_k·F_u,kᵀ`. Returns the
    /// robot block and the product `F_c = F_k⋯F_1` (`None` for no step). From `p_rr = P_rr`
    /// this is the robot block of the prediction; from zero it is the noise `Q_c` that the
    /// steps add, `P_rr ← F_c·P_rr·F_cᵀ + Q_c` (the information form's prediction).
    pub(super) fn propagate(
        &mut self,
        count: usize,
        noise: &MotionNoise,
        control: &mut impl FnMut(&Pose2) -> (f64, f64, f64),
        mut p_rr: Matrix3<f64>,
    ) -> (Matrix3<f64>, Option<Matrix3<f64>>) {
        let mut f_c: Option<Matrix3<f64>> = None;
        for _ in 0..count {
            let pose = self.pose();
            let (v_m_per_s, w_rad_per_s, dt_s) = control(&pose);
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

            let new_rr = f * p_rr * f.transpose() + f_u * sigma * f_u.transpose();
            p_rr = 0.5 * (new_rr + new_rr.transpose());
            // One step applies `F` itself (not `F·I`), so that a single step is bit for bit
            // the textbook prediction.
            f_c = Some(f_c.map_or(f, |c| f * c));
        }
        (p_rr, f_c)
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
