//! The update, eqs. (6)–(7): sequential per observation, Joseph form, symmetric by
//! construction, with known-identity or nearest-neighbour data association.

use super::{EkfError, EkfSlam, Jacobians, MIN_RANGE_M, NEW_LANDMARK_GATE_FACTOR, ScanReport};

use crate::geometry::{Pose2, wrap_angle};
use crate::world::{Association, Observation, SensorParams, observation, observation_jacobians};
use nalgebra::{DMatrix, Matrix2, Matrix2x3, Matrix3, Matrix3x2, Point2, Vector2};

/// Where an observation goes.
enum Target {
    New,
    Landmark(usize),
    Ambiguous,
}

/// How an update writes the covariance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum CovarianceForm {
    /// The Joseph form, valid for any gain (the filter's).
    Joseph,
    /// `P ← P − a·S⁻¹·aᵀ`, the form the Joseph one reduces to with the optimal gain `K = a·S⁻¹`:
    /// the same covariance up to rounding, with half the arithmetic (the planner's
    /// prediction, which runs the same update millions of times).
    OptimalGain,
}

/// Innovation of one observation against one mapped landmark.
struct Innovation {
    nu: Vector2<f64>,
    h_p: Matrix2x3<f64>,
    h_l: Matrix2<f64>,
    s: Matrix2<f64>,
}

impl EkfSlam {
    /// Update with one scan, eqs. (6)–(7).
    ///
    /// Observations are processed one at a time, in the order given, each against the state
    /// left by the previous one. An observation of a landmark not yet in the map initialises it
    /// ([`EkfSlam::landmarks`] gains an entry) instead of updating. A landmark is updated at
    /// most once per scan; further observations associated with it are counted as `rejected`.
    ///
    /// * [`Association::KnownIdentity`]: `obs.beacon` names the landmark.
    /// * [`Association::NearestNeighbour`]: `obs.beacon` is ignored for matching; the
    ///   observation goes to the mapped landmark with the smallest Mahalanobis distance
    ///   `d² = νᵀS⁻¹ν`, if `d² ≤ gate_chi2`; if `d²` exceeds
    ///   [`NEW_LANDMARK_GATE_FACTOR`]` · gate_chi2` for every mapped landmark, it initialises a
    ///   new one (labelled with `obs.beacon`, for evaluation only); otherwise it is rejected.
    ///
    /// The update uses the Joseph form `P ← (I−KH)·P·(I−KH)ᵀ + K·R·Kᵀ`, expanded for the sparse
    /// `H` into `P − K·aᵀ − a·Kᵀ + K·S·Kᵀ` with `a = P·Hᵀ` (valid for any gain `K`, so errors in
    /// `K` only enter to second order). Only the upper triangle is updated, and it is mirrored
    /// once at the end of the scan, so `P` is exactly symmetric whenever the caller sees it;
    /// the cost is `O(n²/2)` per observation plus one `O(n²)` mirror per scan, with no `n×n`
    /// temporary. Bearing innovations are wrapped; `S` is factorised by Cholesky.
    ///
    /// # Errors
    /// All observations are checked first, so these leave the filter untouched:
    /// [`EkfError::NonFiniteMeasurement`], [`EkfError::RangeTooSmall`]. These can occur part
    /// way through a scan, and then the observations before the failing one have been applied:
    /// [`EkfError::PredictedRangeTooSmall`], [`EkfError::InnovationNotPositiveDefinite`].
    pub fn update(
        &mut self,
        obs: &[Observation],
        sensor: &SensorParams,
        association: Association,
    ) -> Result<ScanReport, EkfError> {
        debug_assert!(
            is_symmetric(&self.p),
            "the covariance is not symmetric before the update"
        );
        // During the scan only the upper triangle of P is kept current (every read below goes
        // through `upper`); it is mirrored once at the end, also when an error stops the scan.
        let result = self.update_upper(obs, sensor, association, CovarianceForm::Joseph);
        mirror_upper(&mut self.p);
        // Positive semi-definiteness is not asserted: valid but extreme noise settings lose it
        // by rounding, and the filter reports that as a typed error (`EkfError`) a few updates
        // later, which an assertion here would turn into a panic in debug builds.
        result
    }

    /// [`EkfSlam::update`] without the final mirror: only the upper triangle of `P` is
    /// current afterwards, until [`EkfSlam::mirror_covariance`]. For a caller that runs many
    /// scans in a row (the planner's prediction) and reads `P` only at the end; every step of
    /// the filter reads `P` through its upper triangle, so the result is bit for bit that of
    /// [`EkfSlam::update`] once mirrored. With [`CovarianceForm::OptimalGain`] the covariance
    /// is written in the optimal-gain form instead of the Joseph form: the same update, equal
    /// up to rounding (the planner's prediction; `tests/it/plan_predict.rs` holds the two to
    /// 1e-12 relative).
    pub(crate) fn update_upper(
        &mut self,
        obs: &[Observation],
        sensor: &SensorParams,
        association: Association,
        form: CovarianceForm,
    ) -> Result<ScanReport, EkfError> {
        check_observations(obs)?;
        self.sequential(obs, &measurement_noise(sensor), association, form)
    }

    /// Copies the upper triangle of `P` onto the lower one, after
    /// [`EkfSlam::update_upper`] or `predict_steps_with(…, false)`.
    pub(crate) fn mirror_covariance(&mut self) {
        mirror_upper(&mut self.p);
    }

    /// The sequential per-observation loop of [`EkfSlam::update`].
    fn sequential(
        &mut self,
        obs: &[Observation],
        r: &Matrix2<f64>,
        association: Association,
        form: CovarianceForm,
    ) -> Result<ScanReport, EkfError> {
        let r = *r;
        let mut report = ScanReport {
            observed: obs.len(),
            initialised: 0,
            rejected: 0,
            mean_nis: None,
        };
        let mut used = vec![false; self.landmark_count()];
        let mut nis_sum = 0.0;
        let mut updates = 0usize;
        for o in obs {
            let z = Vector2::new(o.range_m, o.bearing_rad);
            let target = match association {
                Association::KnownIdentity => match self.by_beacon.get(&o.beacon) {
                    Some(&j) => Target::Landmark(j),
                    None => Target::New,
                },
                Association::NearestNeighbour { gate_chi2 } => {
                    self.nearest(o.beacon, &z, &r, gate_chi2)?
                }
            };
            match target {
                Target::Ambiguous => report.rejected += 1,
                Target::New => {
                    self.augment(&z, &r, Some(o.beacon));
                    if association == Association::KnownIdentity {
                        self.by_beacon.insert(o.beacon, self.landmark_count() - 1);
                    }
                    used.push(true);
                    report.initialised += 1;
                }
                Target::Landmark(j) if used[j] => report.rejected += 1,
                Target::Landmark(j) => {
                    let inn = self.innovation(o.beacon, j, &z, &r)?;
                    nis_sum += match form {
                        CovarianceForm::Joseph => self.apply_update(o.beacon, j, &inn)?,
                        CovarianceForm::OptimalGain => {
                            self.apply_optimal_gain(o.beacon, j, &inn)?
                        }
                    };
                    updates += 1;
                    used[j] = true;
                }
            }
        }
        if updates > 0 {
            report.mean_nis = Some(nis_sum / updates as f64);
        }
        Ok(report)
    }

    /// The mapped landmark with the smallest Mahalanobis distance to `z` if within the gate,
    /// a new landmark if far outside it, else ambiguous.
    fn nearest(
        &self,
        beacon: usize,
        z: &Vector2<f64>,
        r: &Matrix2<f64>,
        gate_chi2: f64,
    ) -> Result<Target, EkfError> {
        let mut best: Option<(usize, f64)> = None;
        for j in 0..self.landmark_count() {
            let inn = self.innovation(beacon, j, z, r)?;
            let Some(chol) = inn.s.cholesky() else {
                return Err(EkfError::InnovationNotPositiveDefinite {
                    beacon,
                    landmark: j,
                });
            };
            let d2 = inn.nu.dot(&chol.solve(&inn.nu));
            if best.is_none_or(|(_, b)| d2 < b) {
                best = Some((j, d2));
            }
        }
        Ok(match best {
            Some((j, d2)) if d2 <= gate_chi2 => Target::Landmark(j),
            Some((_, d2)) if d2 <= NEW_LANDMARK_GATE_FACTOR * gate_chi2 => Target::Ambiguous,
            _ => Target::New,
        })
    }

    /// Innovation `ν = z − h(x̂)` (bearing wrapped), the Jacobian blocks and
    /// `S = H·P·Hᵀ + R` for landmark `j`, using only the 5×5 block of `P` that `H` touches.
    fn innovation(
        &self,
        beacon: usize,
        j: usize,
        z: &Vector2<f64>,
        r: &Matrix2<f64>,
    ) -> Result<Innovation, EkfError> {
        let l = 3 + 2 * j;
        let (pose, lm, zhat) = self.predicted_observation(beacon, j)?;
        let (h_p, h_l) = self.observation_jacobians_of(beacon, j, &pose, &lm)?;
        let nu = Vector2::new(z[0] - zhat[0], wrap_angle(z[1] - zhat[1]));
        let p_rr = Matrix3::from_fn(|a, b| upper(&self.p, a, b));
        let p_rl = Matrix3x2::from_fn(|a, b| upper(&self.p, a, l + b));
        let p_ll = Matrix2::from_fn(|a, b| upper(&self.p, l + a, l + b));
        let hph = h_p * p_rr * h_p.transpose()
            + h_p * p_rl * h_l.transpose()
            + h_l * p_rl.transpose() * h_p.transpose()
            + h_l * p_ll * h_l.transpose();
        let s = 0.5 * (hph + hph.transpose()) + r;
        Ok(Innovation { nu, h_p, h_l, s })
    }

    /// The robot's mean pose, landmark `j`'s mean and the observation `h` predicted from
    /// them, or the error if the predicted range is below [`MIN_RANGE_M`].
    pub(super) fn predicted_observation(
        &self,
        beacon: usize,
        j: usize,
    ) -> Result<(Pose2, Point2<f64>, Vector2<f64>), EkfError> {
        let l = 3 + 2 * j;
        let pose = self.pose();
        let lm = Point2::new(self.x[l], self.x[l + 1]);
        let zhat = observation(&pose, &lm);
        if zhat[0].is_nan() || zhat[0] < MIN_RANGE_M {
            return Err(EkfError::PredictedRangeTooSmall {
                beacon,
                landmark: j,
                range_m: zhat[0],
                min_range_m: MIN_RANGE_M,
            });
        }
        Ok((pose, lm, zhat))
    }

    /// The observation Jacobians of landmark `j` at the current state, as
    /// [`EkfSlam::update`] takes them, with the same errors.
    pub(super) fn observation_block(
        &self,
        beacon: usize,
        j: usize,
    ) -> Result<(Matrix2x3<f64>, Matrix2<f64>), EkfError> {
        let (pose, lm, _) = self.predicted_observation(beacon, j)?;
        self.observation_jacobians_of(beacon, j, &pose, &lm)
    }

    /// The observation Jacobians for landmark `j`: at the current `pose` and landmark `lm`
    /// ([`Jacobians::Standard`]), or at the robot's propagated pose and the landmark's first
    /// estimate ([`Jacobians::FirstEstimates`]).
    fn observation_jacobians_of(
        &self,
        beacon: usize,
        j: usize,
        pose: &Pose2,
        lm: &Point2<f64>,
    ) -> Result<(Matrix2x3<f64>, Matrix2<f64>), EkfError> {
        match self.jacobians {
            Jacobians::Standard => Ok(observation_jacobians(pose, lm)),
            Jacobians::Ideal => {
                let (at_pose, at_lm) = self
                    .true_observation_point(self.labels[j])
                    .unwrap_or((*pose, *lm));
                Ok(observation_jacobians(&at_pose, &at_lm))
            }
            Jacobians::FirstEstimates => {
                let (at_pose, at_lm) = (&self.propagated_pose, &self.first_estimates[j]);
                let range_m = (at_lm - at_pose.position()).norm();
                if range_m.is_nan() || range_m < MIN_RANGE_M {
                    return Err(EkfError::PredictedRangeTooSmall {
                        beacon,
                        landmark: j,
                        range_m,
                        min_range_m: MIN_RANGE_M,
                    });
                }
                Ok(observation_jacobians(at_pose, at_lm))
            }
        }
    }

    /// Applies one Joseph-form update for landmark `j`; returns the NIS `νᵀS⁻¹ν`.
    fn apply_update(&mut self, beacon: usize, j: usize, inn: &Innovation) -> Result<f64, EkfError> {
        let l = 3 + 2 * j;
        let n = self.x.len();
        let chol = factor(inn, beacon, j)?;
        let s_inv = chol.inverse();
        let s = inn.s;

        // a = P·Hᵀ (n×2), K = a·S⁻¹, c = K·S − a (zero for the optimal gain up to rounding),
        // stored column-wise so that the loops below vectorise.
        let mut scratch = std::mem::take(&mut self.scratch);
        // Every entry is written before it is read: no need to clear.
        scratch.resize(6 * n, 0.0);
        let (a0, rest) = scratch.split_at_mut(n);
        let (a1, rest) = rest.split_at_mut(n);
        let (k0, rest) = rest.split_at_mut(n);
        let (k1, rest) = rest.split_at_mut(n);
        let (c0, c1) = rest.split_at_mut(n);
        self.cross_covariance(l, inn, a0, a1);
        for i in 0..n {
            k0[i] = a0[i] * s_inv[(0, 0)] + a1[i] * s_inv[(1, 0)];
            k1[i] = a0[i] * s_inv[(0, 1)] + a1[i] * s_inv[(1, 1)];
            c0[i] = k0[i] * s[(0, 0)] + k1[i] * s[(1, 0)] - a0[i];
            c1[i] = k0[i] * s[(0, 1)] + k1[i] * s[(1, 1)] - a1[i];
        }

        for i in 0..n {
            self.x[i] += k0[i] * inn.nu[0] + k1[i] * inn.nu[1];
        }
        self.x[2] = wrap_angle(self.x[2]);

        // Upper triangle, column by column (contiguous in column-major storage):
        // P_ij += K_i·c_j − a_i·K_j, which equals the Joseph form entry. The lower triangle is
        // mirrored once per scan by `update` (once per action by the planner).
        let data = self.p.as_mut_slice();
        for jj in 0..n {
            let (k0j, k1j, c0j, c1j) = (k0[jj], k1[jj], c0[jj], c1[jj]);
            let col = &mut data[jj * n..jj * n + jj + 1];
            let m = col.len();
            for ((((pij, &k0i), &k1i), &a0i), &a1i) in col
                .iter_mut()
                .zip(&k0[..m])
                .zip(&k1[..m])
                .zip(&a0[..m])
                .zip(&a1[..m])
            {
                *pij += k0i * c0j + k1i * c1j - a0i * k0j - a1i * k1j;
            }
        }
        self.scratch = scratch;
        Ok(inn.nu.dot(&(s_inv * inn.nu)))
    }

    /// `a = P·Hᵀ` for landmark `l = 3 + 2j`: its two columns into `a0`, `a1` (length `n`),
    /// reading `P` through its upper triangle.
    fn cross_covariance(&self, l: usize, inn: &Innovation, a0: &mut [f64], a1: &mut [f64]) {
        let n = self.x.len();
        // Row i of P's columns 0, 1, 2, l, l + 1, read through the upper triangle: for
        // i ≥ 3 the robot entries sit at the top of column i, the landmark ones in
        // columns l, l + 1 (i ≤ l) or in column i (i > l + 1).
        let data = self.p.as_slice();
        let (hp, hl) = (&inn.h_p, &inn.h_l);
        let row = |i: usize| -> [f64; 5] {
            if i < 3 || i == l + 1 {
                let p = &self.p;
                [
                    upper(p, i, 0),
                    upper(p, i, 1),
                    upper(p, i, 2),
                    upper(p, i, l),
                    upper(p, i, l + 1),
                ]
            } else if i <= l {
                let c = &data[i * n..i * n + 3];
                [c[0], c[1], c[2], data[l * n + i], data[(l + 1) * n + i]]
            } else {
                let c = &data[i * n..(i + 1) * n];
                [c[0], c[1], c[2], c[l], c[l + 1]]
            }
        };
        for i in 0..n {
            let [p0, p1, p2, pl0, pl1] = row(i);
            a0[i] = p0 * hp[(0, 0)]
                + p1 * hp[(0, 1)]
                + p2 * hp[(0, 2)]
                + pl0 * hl[(0, 0)]
                + pl1 * hl[(0, 1)];
            a1[i] = p0 * hp[(1, 0)]
                + p1 * hp[(1, 1)]
                + p2 * hp[(1, 2)]
                + pl0 * hl[(1, 0)]
                + pl1 * hl[(1, 1)];
        }
    }

    /// [`EkfSlam::apply_update`] in the optimal-gain form ([`CovarianceForm::OptimalGain`]):
    /// with `S = L·Lᵀ` (Cholesky) and `b = a·L⁻ᵀ`, `P ← P − b·bᵀ` (two multiply–adds per entry
    /// of the upper triangle, against four for the Joseph form) and `x ← x + a·S⁻¹·ν`.
    fn apply_optimal_gain(
        &mut self,
        beacon: usize,
        j: usize,
        inn: &Innovation,
    ) -> Result<f64, EkfError> {
        let l = 3 + 2 * j;
        let n = self.x.len();
        let chol = factor(inn, beacon, j)?;
        let lo = chol.l();
        let (l00, l10, l11) = (lo[(0, 0)], lo[(1, 0)], lo[(1, 1)]);
        let mut scratch = std::mem::take(&mut self.scratch);
        scratch.resize(2 * n, 0.0);
        let (b0, b1) = scratch.split_at_mut(n);
        self.cross_covariance(l, inn, b0, b1);
        // b = a·L⁻ᵀ, row by row: b0 = a0 / l00, b1 = (a1 − l10·b0) / l11.
        for (b0i, b1i) in b0.iter_mut().zip(b1.iter_mut()) {
            *b0i /= l00;
            *b1i = (*b1i - l10 * *b0i) / l11;
        }
        // The whitened innovation u = L⁻¹ν: x += b·u, NIS = |u|².
        let u0 = inn.nu[0] / l00;
        let u1 = (inn.nu[1] - l10 * u0) / l11;
        for ((xi, &b0i), &b1i) in self.x.iter_mut().zip(b0.iter()).zip(b1.iter()) {
            *xi += b0i * u0 + b1i * u1;
        }
        self.x[2] = wrap_angle(self.x[2]);
        let data = self.p.as_mut_slice();
        for jj in 0..n {
            let (b0j, b1j) = (b0[jj], b1[jj]);
            let col = &mut data[jj * n..jj * n + jj + 1];
            let m = col.len();
            for ((pij, &b0i), &b1i) in col.iter_mut().zip(&b0[..m]).zip(&b1[..m]) {
                *pij -= b0i * b0j + b1i * b1j;
            }
        }
        self.scratch = scratch;
        Ok(u0 * u0 + u1 * u1)
    }
}

/// Why a measured observation cannot be fused: a check both SLAM back ends make on a whole
/// scan before they apply any of it ([`check_observations`]); each turns it into its own
/// error.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum InvalidObservation {
    /// A measurement is NaN or infinite.
    NonFinite {
        beacon: usize,
        range_m: f64,
        bearing_rad: f64,
    },
    /// A measured range is below [`MIN_RANGE_M`].
    RangeTooSmall { beacon: usize, range_m: f64 },
}

/// Every observation of a scan checked before any is applied: finite, and a range of at
/// least [`MIN_RANGE_M`].
pub(crate) fn check_observations(obs: &[Observation]) -> Result<(), InvalidObservation> {
    for o in obs {
        if !o.range_m.is_finite() || !o.bearing_rad.is_finite() {
            return Err(InvalidObservation::NonFinite {
                beacon: o.beacon,
                range_m: o.range_m,
                bearing_rad: o.bearing_rad,
            });
        }
        if o.range_m < MIN_RANGE_M {
            return Err(InvalidObservation::RangeTooSmall {
                beacon: o.beacon,
                range_m: o.range_m,
            });
        }
    }
    Ok(())
}

impl From<InvalidObservation> for EkfError {
    fn from(e: InvalidObservation) -> Self {
        match e {
            InvalidObservation::NonFinite {
                beacon,
                range_m,
                bearing_rad,
            } => EkfError::NonFiniteMeasurement {
                beacon,
                range_m,
                bearing_rad,
            },
            InvalidObservation::RangeTooSmall { beacon, range_m } => EkfError::RangeTooSmall {
                beacon,
                range_m,
                min_range_m: MIN_RANGE_M,
            },
        }
    }
}

/// The measurement noise `R = diag(σ_r², σ_b²)` of `sensor`.
pub(super) fn measurement_noise(sensor: &SensorParams) -> Matrix2<f64> {
    Matrix2::new(
        sensor.sigma_range_m * sensor.sigma_range_m,
        0.0,
        0.0,
        sensor.sigma_bearing_rad * sensor.sigma_bearing_rad,
    )
}

/// The Cholesky factor of the innovation covariance `S` of `inn`, or the error naming the
/// beacon and the landmark.
fn factor(
    inn: &Innovation,
    beacon: usize,
    j: usize,
) -> Result<nalgebra::Cholesky<f64, nalgebra::U2>, EkfError> {
    inn.s
        .cholesky()
        .ok_or(EkfError::InnovationNotPositiveDefinite {
            beacon,
            landmark: j,
        })
}

/// `P[i, j]` read from the upper triangle (valid while the lower one is stale).
#[inline]
pub(super) fn upper(p: &DMatrix<f64>, i: usize, j: usize) -> f64 {
    if i <= j { p[(i, j)] } else { p[(j, i)] }
}

/// Copies the upper triangle of `p` onto the lower one.
/// Whether `p` is symmetric to `1e-12` relative to its largest entry (checked in debug builds
/// at the update). A covariance with a non-finite entry passes: the update reports the
/// diverged filter as an error.
fn is_symmetric(p: &DMatrix<f64>) -> bool {
    if p.iter().any(|x| !x.is_finite()) {
        return true;
    }
    let tol = 1e-12 * p.amax();
    let n = p.nrows();
    (0..n).all(|j| (0..j).all(|i| (p[(i, j)] - p[(j, i)]).abs() <= tol))
}

pub(super) fn mirror_upper(p: &mut DMatrix<f64>) {
    let n = p.nrows();
    let data = p.as_mut_slice();
    for j in 0..n {
        for i in 0..j {
            data[i * n + j] = data[j * n + i];
        }
    }
}
