//! Linearising the factors into the dense block, eliminating poses, solving and
//! back-substitution.

use super::elimination::{Block, Conditional};
use super::factors;
use super::{Smoother, SmootherError};
use crate::ekf::MIN_RANGE_M;
use nalgebra::{DMatrix, DVector, Dyn, Point2, Vector2, Vector3};

impl Smoother {
    /// [`factors::range_bearing`] with the range checked against [`MIN_RANGE_M`].
    pub(super) fn checked_residual(
        &self,
        k: usize,
        pose: &Vector3<f64>,
        j: usize,
        landmark: &Point2<f64>,
        z: &Vector2<f64>,
    ) -> Result<factors::RangeBearing, SmootherError> {
        let range_m = (landmark - Point2::new(pose[0], pose[1])).norm();
        if range_m.is_nan() || range_m < MIN_RANGE_M {
            return Err(SmootherError::PredictedRangeTooSmall {
                keyframe: k,
                beacon: self.landmarks[j].label,
                range_m,
                min_range_m: MIN_RANGE_M,
            });
        }
        Ok(factors::range_bearing(pose, landmark, z))
    }

    /// Adds the factors of keyframe `k` (its prior if `k = 0`, its observations) to
    /// `block`, linearised at the linearisation points plus `at` (steps of the pose and the
    /// landmarks in block order; landmarks first observed here are appended).
    pub(super) fn add_factors(
        &self,
        k: usize,
        block: &mut Block,
        at: &DVector<f64>,
    ) -> Result<(), SmootherError> {
        if k == 0 {
            let step: Vector3<f64> = at.fixed_rows::<3>(0).into_owned();
            let (e, j) = factors::prior(&(self.keyframes[0].lin + step), &self.prior_mean);
            let a = self.prior_w * j;
            block.add_pose(&a, &(a * step - self.prior_w * e));
        }
        self.add_observations(k, 0, block, at)
    }

    /// Adds the observations of keyframe `k` from the `from`-th on (see
    /// [`Smoother::add_factors`]).
    pub(super) fn add_observations(
        &self,
        k: usize,
        from: usize,
        block: &mut Block,
        at: &DVector<f64>,
    ) -> Result<(), SmootherError> {
        let kf = &self.keyframes[k];
        let step_p: Vector3<f64> = at.fixed_rows::<3>(0).into_owned();
        let pose = kf.lin + step_p;
        for m in kf.observations.iter().skip(from) {
            while block.landmarks() <= m.landmark {
                block.grow();
            }
            let l = 3 + 2 * m.landmark;
            let step_l = if l + 1 < at.len() {
                Vector2::new(at[l], at[l + 1])
            } else {
                Vector2::zeros()
            };
            let lm = self.landmarks[m.landmark].lin + step_l;
            let (e, h_p, h_l) = self.checked_residual(k, &pose, m.landmark, &lm, &m.z)?;
            let a_p = m.w * h_p;
            let a_l = m.w * h_l;
            let b = a_p * step_p + a_l * step_l - m.w * e;
            block.add_observation(m.landmark, &a_p, &a_l, &b);
        }
        Ok(())
    }

    /// Adds keyframe `k`'s odometry factor (linearised at its linearisation point plus
    /// `step`, the next keyframe's at its linearisation point) and eliminates pose `k`.
    pub(super) fn eliminate(
        &self,
        k: usize,
        block: &mut Block,
        step: &Vector3<f64>,
    ) -> Result<Conditional, SmootherError> {
        let (Some((odometry, w)), Some(next)) =
            (&self.keyframes[k].odometry, self.keyframes.get(k + 1))
        else {
            return Err(SmootherError::NotPositiveDefinite { keyframe: k });
        };
        let (e, j_a, j_b) = odometry.residual(&(self.keyframes[k].lin + step), &next.lin);
        let a_t = w * j_a;
        let a_n = w * j_b;
        let b = a_t * step - w * e;
        block
            .eliminate_into(&a_t, &a_n, &b)
            .ok_or(SmootherError::NotPositiveDefinite { keyframe: k })
    }

    /// Solves the dense block for the steps of the newest keyframe and the landmarks and
    /// keeps the first three columns of its inverse.
    pub(super) fn solve(&mut self, k: usize) -> Result<(), SmootherError> {
        let chol: nalgebra::Cholesky<f64, Dyn> = self
            .block
            .factor()
            .ok_or(SmootherError::NotPositiveDefinite { keyframe: k })?;
        self.delta = chol.solve(&self.block.eta);
        let n = self.delta.len();
        let mut e = DMatrix::zeros(n, 3);
        for i in 0..3 {
            e[(i, i)] = 1.0;
        }
        self.cov_cols = chol.solve(&e);
        Ok(())
    }

    /// The step of every keyframe pose, by back-substitution from the newest.
    pub(super) fn back_substitute(&self) -> Result<Vec<Vector3<f64>>, SmootherError> {
        let count = self.keyframes.len();
        let mut out = vec![Vector3::zeros(); count];
        let mut sep = self.delta.as_slice().to_vec();
        out[count - 1] = self.delta.fixed_rows::<3>(0).into_owned();
        for k in (0..count - 1).rev() {
            let Some(c) = &self.keyframes[k].conditional else {
                return Err(SmootherError::NotPositiveDefinite { keyframe: k });
            };
            sep[..3].copy_from_slice(out[k + 1].as_slice());
            out[k] = c
                .solve(&sep)
                .ok_or(SmootherError::NotPositiveDefinite { keyframe: k })?;
        }
        Ok(out)
    }
}
