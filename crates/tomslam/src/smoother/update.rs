//! The filter steps of a smoother: prediction (odometry) and the update with a scan.

use super::elimination::Block;
use super::factors;
use super::{Keyframe, Landmark, Measured, Smoother, SmootherError};
use crate::ekf::{ScanReport, check_observations};
use crate::geometry::Pose2;
use crate::world::{Association, MotionNoise, Observation, SensorParams, inverse_observation};
use nalgebra::{Matrix2, Vector2, Vector3};

/// The sensor whitening `diag(1/σ_r, 1/σ_b)`.
fn sensor_whitening(sensor: &SensorParams) -> Matrix2<f64> {
    Matrix2::new(
        1.0 / sensor.sigma_range_m,
        0.0,
        0.0,
        1.0 / sensor.sigma_bearing_rad,
    )
}

impl Smoother {
    /// Prediction: the commands `(v, ω)` held for `dt_s`, composed into the odometry since
    /// the newest keyframe, with the process noise `noise` (as the EKF's).
    pub fn predict(&mut self, v_m_per_s: f64, w_rad_per_s: f64, dt_s: f64, noise: &MotionNoise) {
        self.pending.step(v_m_per_s, w_rad_per_s, dt_s, noise);
    }

    /// Update with one scan: the observations fused at the current pose (known identity; a
    /// landmark is used once per scan, further observations of it are `rejected`). A scan
    /// with observations makes a new keyframe at the current pose; the relinearisation rule
    /// runs every [`SmootherConfig::relinearise_every`] keyframes. `mean_nis` is the mean over
    /// the scan's observations of mapped landmarks of `νᵀS⁻¹ν`, with `S` from the joint
    /// covariance before the scan.
    ///
    /// [`SmootherConfig::relinearise_every`]: crate::smoother::SmootherConfig::relinearise_every
    ///
    /// # Errors
    /// [`SmootherError::UnsupportedAssociation`], [`SmootherError::NonFiniteMeasurement`] and
    /// [`SmootherError::RangeTooSmall`] leave the smoother untouched; the others can occur
    /// part way.
    pub fn update(
        &mut self,
        obs: &[Observation],
        sensor: &SensorParams,
        association: Association,
    ) -> Result<ScanReport, SmootherError> {
        if association != Association::KnownIdentity {
            return Err(SmootherError::UnsupportedAssociation);
        }
        check_observations(obs)?;
        let mut report = ScanReport {
            observed: obs.len(),
            initialised: 0,
            rejected: 0,
            mean_nis: None,
        };
        // Which observations are fused: the first of each beacon in the scan.
        let mut seen = std::collections::BTreeSet::new();
        let fused: Vec<&Observation> = obs.iter().filter(|o| seen.insert(o.beacon)).collect();
        report.rejected = obs.len() - fused.len();
        if fused.is_empty() {
            return Ok(report);
        }
        if self.pending.steps > 0 {
            self.new_keyframe()?;
        }
        let k = self.keyframes.len() - 1;
        report.mean_nis = self.nis(&fused, sensor, k)?;
        let w = sensor_whitening(sensor);
        let at = Pose2::from_vector(&self.tip_estimate());
        let before = self.keyframes[k].observations.len();
        for o in fused {
            let z = Vector2::new(o.range_m, o.bearing_rad);
            let landmark = match self.by_beacon.get(&o.beacon) {
                Some(&j) => j,
                None => {
                    let j = self.landmarks.len();
                    self.landmarks.push(Landmark {
                        label: o.beacon,
                        lin: inverse_observation(&at, &z),
                        first_keyframe: k,
                    });
                    self.by_beacon.insert(o.beacon, j);
                    report.initialised += 1;
                    j
                }
            };
            self.keyframes[k]
                .observations
                .push(Measured { landmark, z, w });
        }
        // The factors just added, linearised at the current estimate.
        let mut block = std::mem::replace(&mut self.block, Block::empty());
        let at_delta = self
            .delta
            .clone()
            .resize_vertically(3 + 2 * self.landmarks.len(), 0.0);
        let result = self.add_observations(k, before, &mut block, &at_delta);
        self.block = block;
        result?;
        self.delta = at_delta;
        self.solve(k)?;
        self.since_check += 1;
        if self.since_check >= self.config.relinearise_every.max(1) {
            self.since_check = 0;
            self.relinearise(false)?;
        }
        Ok(report)
    }

    /// Closes the odometry since the newest keyframe into a new keyframe at the current pose
    /// estimate, eliminating the previous one.
    fn new_keyframe(&mut self) -> Result<(), SmootherError> {
        let tip = self.keyframes.len() - 1;
        let from = self.tip_estimate();
        let lin = self.pending.apply(&from);
        let odometry = std::mem::take(&mut self.pending);
        let w = factors::whitening(&odometry.covariance).ok_or(SmootherError::BadNoise {
            keyframe: tip,
            what: "odometry",
        })?;
        self.keyframes[tip].odometry = Some((odometry, w));
        self.keyframes.push(Keyframe {
            lin,
            observations: Vec::new(),
            odometry: None,
            conditional: None,
        });
        self.stats.keyframes = self.keyframes.len();
        let step: Vector3<f64> = self.delta.fixed_rows::<3>(0).into_owned();
        let mut block = std::mem::replace(&mut self.block, Block::empty());
        let result = self.eliminate(tip, &mut block, &step);
        self.block = block;
        self.keyframes[tip].conditional = Some(result?);
        // The new pose sits at its estimate: its step is zero, the landmarks' unchanged.
        self.delta.fixed_rows_mut::<3>(0).fill(0.0);
        let k = tip + 1;
        if k.is_multiple_of(self.config.checkpoint_every.max(1)) {
            self.checkpoints.insert(k, self.block.clone());
        }
        Ok(())
    }

    /// The mean NIS of the fused observations of mapped landmarks against the covariance
    /// before the scan; `None` if there are none.
    fn nis(
        &self,
        fused: &[&Observation],
        sensor: &SensorParams,
        k: usize,
    ) -> Result<Option<f64>, SmootherError> {
        let mapped: Vec<(usize, &Observation)> = fused
            .iter()
            .filter_map(|o| self.by_beacon.get(&o.beacon).map(|&j| (j, *o)))
            .collect();
        if mapped.is_empty() {
            return Ok(None);
        }
        let p = self.covariance();
        let pose = self.tip_estimate();
        let estimates = self.landmark_estimates();
        let r = Matrix2::new(
            sensor.sigma_range_m * sensor.sigma_range_m,
            0.0,
            0.0,
            sensor.sigma_bearing_rad * sensor.sigma_bearing_rad,
        );
        let mut sum = 0.0;
        for &(j, o) in &mapped {
            let z = Vector2::new(o.range_m, o.bearing_rad);
            let (e, h_p, h_l) = self.checked_residual(k, &pose, j, &estimates[j], &z)?;
            let l = 3 + 2 * j;
            let mut h = nalgebra::Matrix2x5::zeros();
            h.fixed_view_mut::<2, 3>(0, 0).copy_from(&h_p);
            h.fixed_view_mut::<2, 2>(0, 3).copy_from(&h_l);
            let mut sub = nalgebra::Matrix5::zeros();
            let idx = [0, 1, 2, l, l + 1];
            for (a, &ia) in idx.iter().enumerate() {
                for (b, &ib) in idx.iter().enumerate() {
                    sub[(a, b)] = p[(ia, ib)];
                }
            }
            let s = h * sub * h.transpose() + r;
            let s = 0.5 * (s + s.transpose());
            let Some(chol) = s.cholesky() else {
                return Err(SmootherError::NotPositiveDefinite { keyframe: k });
            };
            sum += e.dot(&chol.solve(&e));
        }
        Ok(Some(sum / mapped.len() as f64))
    }
}
