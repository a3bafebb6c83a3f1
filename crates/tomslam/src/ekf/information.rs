//! The filter's recursion in information form, `Y = P⁻¹`, for predictions with zero
//! innovations (the planner's noise-free predicted scans, `crate::plan::predicted_scan`).
//!
//! With zero innovations an update leaves the mean where it is, so the linearisation points of
//! every observation of a scan, and of every later step, do not depend on the covariance: the
//! same recursion can run on `Y`, where an observation is sparse.
//!
//! * **An observation** of landmark `l` adds `Hᵀ·R⁻¹·H` to `Y`, `H = [H_p, H_l]` on the robot
//!   and landmark columns: three small blocks, where the covariance form's update touches all
//!   of `P`. The sequential updates of one scan at one linearisation point are one batch
//!   update, and in information form the sum of the observations' terms.
//! * **An initialisation** appends the landmark's rows and columns: the information form of
//!   the augmentation `A·blkdiag(P, R)·Aᵀ`, `A = [[I, 0], [G_v, G_z]]`, is
//!   `[[Y + G_vᵀ·W·G_v, −G_vᵀ·W], [−W·G_v, W]]` with `W = (G_z·R·G_zᵀ)⁻¹` (`G_z` of the
//!   range–bearing inverse is invertible: its determinant is the range).
//! * **The prediction** of the ticks between two scans is `P ← F·P·Fᵀ + E·Q_c·Eᵀ` with
//!   `F = blkdiag(F_c, I)` (the filter's composed step, [`EkfSlam::propagate`]). In
//!   information form that is `Y ← F⁻ᵀ·Y·F⁻¹` on the robot rows and columns, then the
//!   matrix inversion lemma `Y ← Y − U·C·Uᵀ` with `U = Y·E` (the robot columns) and
//!   `C = Q_c·(I + U_r·Q_c)⁻¹` (`U_r` the robot block; this form holds for a singular `Q_c`,
//!   as while rotating on the spot): one rank-3 correction per scan that fuses an
//!   observation. The steps up to such a scan are composed first (`P ← F₂·(F₁·P·F₁ᵀ +
//!   Q₁)·F₂ᵀ + Q₂` is `F·P·Fᵀ + Q` with `F = F₂·F₁`, `Q = F₂·Q₁·F₂ᵀ + Q₂`), so that the scans
//!   that fuse nothing (a rotation on the spot behind the viewpoint gate) cost no pass over
//!   `Y`, as they cost the covariance form only its robot rows.
//!
//! Only the upper triangle of `Y` is kept; the covariance is `Y⁻¹` at the end. The result is
//! the covariance form's up to rounding, which the two inversions amplify by the condition
//! number of `P` (`tests/it/plan_predict.rs` holds the two to 1e-9 relative).

use super::update::{check_observations, measurement_noise, mirror_upper};
use super::{EkfError, EkfSlam};
use crate::geometry::{Pose2, wrap_angle};
use crate::world::{MotionNoise, Observation, SensorParams};
use nalgebra::{DMatrix, Matrix2, Matrix2x3, Matrix3, Vector2, Vector3};

/// The largest condition number of `P` (bounded from below by the squared ratio of its
/// Cholesky factor's largest and smallest diagonal entries) at which the information form is
/// used: the inversions at both ends lose about `κ·ε` relative, 1e-9 at `κ = 1e7`, the bound
/// `tests/it/plan_predict.rs` holds the form to.
const MAX_CONDITION: f64 = 1e7;

/// The information matrix `Y = P⁻¹` of a filter, its upper triangle current, while the
/// filter's own covariance is stale (between [`EkfSlam::information`] and
/// [`EkfSlam::set_information`]).
#[derive(Clone, Debug)]
pub(crate) struct Information {
    /// `Y` (its upper triangle); `None` until the first scan that fuses an observation
    /// needs it (an action that fuses nothing, such as a rotation on the spot behind the
    /// viewpoint gate, then ends without an inversion).
    y: Option<DMatrix<f64>>,
    /// The prediction not yet applied to `Y`, `P ← F·P·Fᵀ + E·Q·Eᵀ` as `(F, Q)` on the robot
    /// block: the steps since the last scan that fused an observation, composed (a scan
    /// period without observations, as while rotating on the spot behind the viewpoint
    /// gate, then costs no pass over `Y`).
    pending: Option<(Matrix3<f64>, Matrix3<f64>)>,
    /// `Y·E` (the robot columns of `Y`), column after column: reused work space of the
    /// prediction.
    u: Vec<f64>,
}

impl EkfSlam {
    /// The information form of this filter's covariance, or `None` if the covariance is not
    /// positive definite (as at the start of a mission, where the robot pose is known
    /// exactly) or too badly conditioned ([`MAX_CONDITION`]).
    pub(crate) fn information(&self) -> Option<Information> {
        let mut info = self.information_when_needed();
        info.y = Some(spd_inverse(&self.p)?);
        Some(info)
    }

    /// [`EkfSlam::information`] computed only when first needed: the checks then fail at
    /// the first scan that fuses an observation ([`EkfSlam::update_information`] returns
    /// `Ok(false)`).
    pub(crate) fn information_when_needed(&self) -> Information {
        Information {
            y: None,
            pending: None,
            u: Vec::new(),
        }
    }

    /// The covariance back from its information form, `P = Y⁻¹` (made exactly symmetric);
    /// `false`, leaving the filter's covariance stale, if `Y` is not positive definite or too
    /// badly conditioned.
    pub(crate) fn set_information(&mut self, mut info: Information) -> bool {
        if info.y.is_none() {
            // Nothing fused: the pending prediction on the covariance itself, in `O(n)`.
            if let Some((f_c, q_c)) = info.pending {
                let p_rr = self.p.fixed_view::<3, 3>(0, 0).into_owned();
                let p_rr = f_c * p_rr * f_c.transpose() + q_c;
                let p_rr = 0.5 * (p_rr + p_rr.transpose());
                self.p.fixed_view_mut::<3, 3>(0, 0).copy_from(&p_rr);
                self.apply_to_robot_rows(&f_c, true);
            }
            return true;
        }
        if !self.flush_information(&mut info) {
            return false;
        }
        let Some(y) = &info.y else { return false };
        match spd_inverse(y) {
            Some(p) => {
                self.p = p;
                true
            }
            None => false,
        }
    }

    /// [`EkfSlam::predict_steps_with`] on the information form: the same mean, Jacobians and
    /// composed step, kept pending until the next scan that fuses an observation (or the end)
    /// applies it to `Y`.
    pub(crate) fn predict_information(
        &mut self,
        info: &mut Information,
        count: usize,
        noise: &MotionNoise,
        mut control: impl FnMut(&Pose2) -> (f64, f64, f64),
    ) {
        let (q_c, f_c) = self.propagate(count, noise, &mut control, Matrix3::zeros());
        let Some(f_c) = f_c else { return };
        info.pending = Some(match info.pending {
            None => (f_c, q_c),
            Some((f, q)) => {
                let q = f_c * q * f_c.transpose() + q_c;
                (f_c * f, 0.5 * (q + q.transpose()))
            }
        });
    }
    /// [`EkfSlam::update`] with known identities on the information form, for observations
    /// with zero innovation: the same checks and errors, each mapped landmark updated at most
    /// once (further observations of it rejected), a beacon not yet mapped initialised. The
    /// mean stays where it is (the innovation is zero); its heading is wrapped as after any
    /// update. `Ok(false)` (the information form no longer current) if a new landmark's
    /// measurement covariance `G_z·R·G_zᵀ` is singular (a zero sensor noise).
    pub(crate) fn update_information(
        &mut self,
        info: &mut Information,
        obs: &[Observation],
        sensor: &SensorParams,
    ) -> Result<bool, EkfError> {
        check_observations(obs)?;
        if obs.is_empty() {
            return Ok(true);
        }
        if !self.flush_information(info) {
            return Ok(false);
        }
        let Some(y) = info.y.as_mut() else {
            return Ok(false);
        };
        let r = measurement_noise(sensor);
        let r_inv = Matrix2::new(1.0 / r[(0, 0)], 0.0, 0.0, 1.0 / r[(1, 1)]);
        let mut used = vec![false; self.landmark_count()];
        let mut updated = false;
        for o in obs {
            match self.by_beacon.get(&o.beacon) {
                None => {
                    let z = Vector2::new(o.range_m, o.bearing_rad);
                    if !self.augment_information(y, &z, &r, o.beacon) {
                        return Ok(false);
                    }
                    used.push(true);
                }
                Some(&j) if used[j] => {}
                Some(&j) => {
                    let (h_p, h_l) = self.observation_block(o.beacon, j)?;
                    add_observation(y, 3 + 2 * j, &h_p, &h_l, &r_inv);
                    used[j] = true;
                    updated = true;
                }
            }
        }
        if updated {
            self.x[2] = wrap_angle(self.x[2]);
        }
        Ok(true)
    }

    /// [`EkfSlam::augment`] on the information form; `false` if `G_z·R·G_zᵀ` is singular.
    fn augment_information(
        &mut self,
        info_y: &mut DMatrix<f64>,
        z: &Vector2<f64>,
        r: &Matrix2<f64>,
        beacon: usize,
    ) -> bool {
        let (lm, g_v, g_z) = self.augmentation(z, Some(beacon));
        let gzrgz = g_z * r * g_z.transpose();
        let w = 0.5 * (gzrgz + gzrgz.transpose());
        let Some(w) = w.try_inverse() else {
            return false;
        };
        let n = info_y.nrows();
        let old = std::mem::replace(info_y, DMatrix::zeros(0, 0));
        let mut y = old.resize(n + 2, n + 2, 0.0);
        let rr = g_v.transpose() * w * g_v;
        for a in 0..3 {
            for b in a..3 {
                y[(a, b)] += rr[(a, b)];
            }
        }
        let rl = -(g_v.transpose() * w);
        for a in 0..3 {
            for b in 0..2 {
                y[(a, n + b)] = rl[(a, b)];
            }
        }
        y[(n, n)] = w[(0, 0)];
        y[(n, n + 1)] = w[(0, 1)];
        y[(n + 1, n + 1)] = w[(1, 1)];
        *info_y = y;
        self.push_landmark(lm, Some(beacon));
        self.by_beacon.insert(beacon, self.landmark_count() - 1);
        true
    }
}

impl EkfSlam {
    /// Applies the pending prediction to `Y`, inverting the filter's covariance first if `Y`
    /// is not there yet; `false` (the form no longer current) if that covariance is not
    /// positive definite or badly conditioned, or if the composed motion Jacobian is
    /// singular, which the unicycle's never is.
    fn flush_information(&self, info: &mut Information) -> bool {
        if info.y.is_none() {
            match spd_inverse(&self.p) {
                Some(y) => info.y = Some(y),
                None => return false,
            }
        }
        let Some((f_c, q_c)) = info.pending.take() else {
            return true;
        };
        let Some(g) = f_c.try_inverse() else {
            return false;
        };
        let Some(y) = info.y.as_mut() else {
            return false;
        };
        let n = y.nrows();
        // Y ← F⁻ᵀ·Y·F⁻¹ on the robot block and the robot rows of the robot–map block, and
        // U = Y·E (row i of U: Y's robot entries of row i) kept as three columns, so that
        // the correction below vectorises.
        let gt = g.transpose();
        let y_rr = Matrix3::from_fn(|a, b| y[(a.min(b), a.max(b))]);
        let y_rr = gt * y_rr * g;
        let y_rr = 0.5 * (y_rr + y_rr.transpose());
        let u = &mut info.u;
        u.clear();
        u.resize(3 * n, 0.0);
        let (u0, rest) = u.split_at_mut(n);
        let (u1, u2) = rest.split_at_mut(n);
        let data = y.as_mut_slice();
        for (j, top) in data.chunks_exact_mut(n).enumerate() {
            let t = if j < 3 {
                Vector3::new(y_rr[(0, j)], y_rr[(1, j)], y_rr[(2, j)])
            } else {
                gt * Vector3::new(top[0], top[1], top[2])
            };
            top[..3.min(j + 1)].copy_from_slice(&t.as_slice()[..3.min(j + 1)]);
            (u0[j], u1[j], u2[j]) = (t[0], t[1], t[2]);
        }
        // Y ← Y − U·C·Uᵀ, column j less U·(C·u_j).
        let Some(m) = (Matrix3::identity() + y_rr * q_c).try_inverse() else {
            return false;
        };
        let c = q_c * m;
        let c = 0.5 * (c + c.transpose());
        for j in 0..n {
            let vj = c * Vector3::new(u0[j], u1[j], u2[j]);
            let (v0, v1, v2) = (vj[0], vj[1], vj[2]);
            let col = &mut data[j * n..j * n + j + 1];
            let m = col.len();
            for (((yij, a), b), c) in col.iter_mut().zip(&u0[..m]).zip(&u1[..m]).zip(&u2[..m]) {
                *yij -= a * v0 + b * v1 + c * v2;
            }
        }
        true
    }
}

/// `Y += Hᵀ·R⁻¹·H` for `H = [H_p, H_l]` on the robot columns and the landmark columns from
/// `l`, in the upper triangle.
fn add_observation(
    y: &mut DMatrix<f64>,
    l: usize,
    h_p: &Matrix2x3<f64>,
    h_l: &Matrix2<f64>,
    r_inv: &Matrix2<f64>,
) {
    let rr = h_p.transpose() * r_inv * h_p;
    let rl = h_p.transpose() * r_inv * h_l;
    let ll = h_l.transpose() * r_inv * h_l;
    for a in 0..3 {
        for b in a..3 {
            y[(a, b)] += rr[(a, b)];
        }
        for b in 0..2 {
            y[(a, l + b)] += rl[(a, b)];
        }
    }
    y[(l, l)] += ll[(0, 0)];
    y[(l, l + 1)] += ll[(0, 1)];
    y[(l + 1, l + 1)] += ll[(1, 1)];
}

/// The inverse of the symmetric positive definite matrix whose upper triangle `a` holds
/// (exactly symmetric), or `None` if it is not positive definite or its condition number
/// is plainly past [`MAX_CONDITION`]: `A = L·Lᵀ` (Cholesky),
/// `M = L⁻¹` by forward substitution, column after column, and `A⁻¹ = Mᵀ·M`, all on
/// contiguous columns.
fn spd_inverse(a: &DMatrix<f64>) -> Option<DMatrix<f64>> {
    let n = a.nrows();
    let mut full = a.clone();
    mirror_upper(&mut full);
    let l = full.cholesky()?.unpack();
    // (max Lᵢᵢ / min Lᵢᵢ)² bounds the condition number from below: past the limit the
    // rounding of the inversions could reach the tolerance the form is held to.
    let (lo, hi) = l
        .diagonal()
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(lo, hi), &d| {
            (lo.min(d), hi.max(d))
        });
    let ratio = hi / lo;
    if ratio.is_nan() || ratio * ratio > MAX_CONDITION {
        return None;
    }
    let l = l.as_slice();
    // Column j of M = L⁻¹ at m[j·n .. (j + 1)·n], zero above the diagonal.
    let mut m = vec![0.0; n * n];
    for j in 0..n {
        let col = &mut m[j * n..(j + 1) * n];
        col[j] = 1.0;
        for k in j..n {
            let lk = &l[k * n..(k + 1) * n];
            let mk = col[k] / lk[k];
            if !mk.is_finite() {
                return None;
            }
            col[k] = mk;
            for (x, &y) in col[k + 1..].iter_mut().zip(&lk[k + 1..]) {
                *x -= mk * y;
            }
        }
    }
    // (Mᵀ·M)[a, b] = Σ_{k ≥ max(a, b)} M[k, a]·M[k, b].
    let mut out = DMatrix::zeros(n, n);
    for b in 0..n {
        let mb = &m[b * n + b..(b + 1) * n];
        for a in 0..=b {
            let v = dot(&m[a * n + b..(a + 1) * n], mb);
            out[(a, b)] = v;
            out[(b, a)] = v;
        }
    }
    Some(out)
}

/// `Σ x_i·y_i` over the shorter of the two, in four interleaved partial sums (which lets
/// the loop vectorise).
fn dot(x: &[f64], y: &[f64]) -> f64 {
    let m = x.len().min(y.len());
    let (x, y) = (&x[..m], &y[..m]);
    let mut acc = [0.0; 4];
    let (xc, yc) = (x.chunks_exact(4), y.chunks_exact(4));
    let (xr, yr) = (xc.remainder(), yc.remainder());
    for (a, b) in xc.zip(yc) {
        for k in 0..4 {
            acc[k] += a[k] * b[k];
        }
    }
    let tail: f64 = xr.iter().zip(yr).map(|(a, b)| a * b).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}
