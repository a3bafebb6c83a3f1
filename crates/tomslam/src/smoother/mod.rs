//! A second SLAM back end: a smoother over keyframe poses and landmarks, relinearised as it
//! goes.
//!
//! The EKF ([`crate::ekf`]) keeps only the current pose and the map and fixes each
//! linearisation for ever once it has been made. The smoother keeps every keyframe pose and
//! solves the full nonlinear least-squares problem of the run (a factor graph):
//!
//! * a prior on the first pose (its mean and covariance, floored by
//!   [`factors::COVARIANCE_FLOOR`] so that the paper's `P₀ = 0` stays invertible);
//! * an odometry factor between consecutive keyframes: the unicycle of [`crate::world`] with
//!   the EKF's own process noise, composed over the integration steps between them
//!   ([`factors::Odometry`]);
//! * a range–bearing factor per fused observation, with the sensor noise `R` the EKF uses.
//!
//! A keyframe is made at every scan that fuses at least one observation (the viewpoint gate
//! of the closed loop chooses them, as for the EKF); scans that fuse nothing only extend the
//! odometry. Landmarks are associated by their beacon label (known identity; the smoother
//! refuses nearest-neighbour association) and initialised by the inverse observation from
//! the current pose estimate, as the EKF initialises them.
//!
//! # Solving
//!
//! The problem is solved by Gauss–Newton on the steps `δ` from each variable's
//! linearisation point. The poses are eliminated in time order ([`elimination`]): what
//! remains after the older poses is a dense block over the newest pose and the landmarks
//! (`3 + 2m` wide), so a new keyframe costs one elimination and one dense solve of that block,
//! like an information-form EKF step. Its new factors are linearised at the current estimate
//! (the EKF's choice); the difference from the EKF is that the past is relinearised:
//!
//! **Relinearisation rule.** Every [`SmootherConfig::relinearise_every`] keyframes, the steps
//! of every pose are recovered by back-substitution; every variable whose step exceeds
//! [`SmootherConfig::position_threshold_m`] (position, for poses and landmarks) or
//! [`SmootherConfig::heading_threshold_rad`] (heading) moves its linearisation point to its
//! estimate, and every factor from the first one touching such a variable on is relinearised
//! and eliminated again (from the nearest stored checkpoint of the block, one every
//! [`SmootherConfig::checkpoint_every`] keyframes). This is repeated, up to
//! [`SmootherConfig::max_iterations`] Gauss–Newton iterations, until no step exceeds the
//! thresholds (the fluid relinearisation of iSAM2, Kaess et al. 2012, on the time ordering).
//! [`Smoother::relinearise_all`] instead relinearises every variable until the steps are
//! below the thresholds: a batch Gauss–Newton solve.
//!
//! # What it reports
//!
//! The pose estimate is the newest keyframe's, moved on by the odometry since; the pose
//! covariance is the marginal covariance of the *current* pose (the newest keyframe's from
//! the dense block, propagated through that odometry), so the error bound `p` of
//! [`crate::metric`] reads it exactly as it reads the EKF's `P_rr`. [`Smoother::covariance`]
//! gives the joint marginal covariance of the current pose and the landmarks, and
//! [`Smoother::to_ekf`] an EKF built from that estimate and covariance: the controllers and
//! the covariance planner ([`crate::plan`]) predict from it with the EKF's own recursion.

pub mod elimination;
pub mod factors;

use crate::ekf::{EkfSlam, EstimateError, Jacobians, LandmarkEstimate, MIN_RANGE_M, ScanReport};
use crate::geometry::{Pose2, wrap_angle};
use crate::world::{Association, MotionNoise, Observation, SensorParams, inverse_observation};
use elimination::{Block, Conditional};
use factors::Odometry;
use nalgebra::{DMatrix, DVector, Dyn, Matrix2, Matrix3, Point2, Vector2, Vector3};
use std::collections::BTreeMap;

/// Errors of the smoother.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SmootherError {
    /// A measured range is below [`MIN_RANGE_M`].
    #[error("beacon {beacon}: measured range {range_m} m is below the minimum {min_range_m} m")]
    RangeTooSmall {
        /// Beacon index of the observation.
        beacon: usize,
        /// The measured range (m).
        range_m: f64,
        /// The minimum (m).
        min_range_m: f64,
    },
    /// A measurement is NaN or infinite.
    #[error("beacon {beacon}: measurement is not finite (range {range_m}, bearing {bearing_rad})")]
    NonFiniteMeasurement {
        /// Beacon index of the observation.
        beacon: usize,
        /// The measured range (m).
        range_m: f64,
        /// The measured bearing (rad).
        bearing_rad: f64,
    },
    /// The range from a pose estimate to a landmark estimate is below [`MIN_RANGE_M`].
    #[error(
        "keyframe {keyframe}: predicted range {range_m} m to the landmark of beacon {beacon} is below the minimum {min_range_m} m"
    )]
    PredictedRangeTooSmall {
        /// Keyframe index.
        keyframe: usize,
        /// Beacon label of the landmark.
        beacon: usize,
        /// The predicted range (m).
        range_m: f64,
        /// The minimum (m).
        min_range_m: f64,
    },
    /// The smoother associates by beacon label only.
    #[error(
        "the smoother associates observations by beacon label only; nearest-neighbour association is not supported (set sensor.association = \"known_identity\")"
    )]
    UnsupportedAssociation,
    /// The noise of a factor is not a covariance.
    #[error("keyframe {keyframe}: the noise of the {what} is not a covariance")]
    BadNoise {
        /// Keyframe index.
        keyframe: usize,
        /// Which factor.
        what: &'static str,
    },
    /// The information of the problem is not positive definite at a keyframe.
    #[error("keyframe {keyframe}: the information matrix is not positive definite")]
    NotPositiveDefinite {
        /// Keyframe index.
        keyframe: usize,
    },
    /// The estimate could not be handed to an EKF.
    #[error("building an EKF from the smoother's estimate: {0}")]
    Estimate(#[from] EstimateError),
}

/// How the smoother relinearises (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SmootherConfig {
    /// Keyframes between two relinearisation checks. Default 10.
    pub relinearise_every: usize,
    /// A variable whose position step exceeds this (m) is relinearised. Default 0.005.
    pub position_threshold_m: f64,
    /// A pose whose heading step exceeds this (rad) is relinearised. Default 0.25°.
    pub heading_threshold_rad: f64,
    /// Gauss–Newton iterations per check at most. Default 2.
    pub max_iterations: usize,
    /// Keyframes between two stored copies of the dense block. Default 25.
    pub checkpoint_every: usize,
}

impl Default for SmootherConfig {
    fn default() -> Self {
        Self {
            relinearise_every: 10,
            position_threshold_m: 0.005,
            heading_threshold_rad: 0.25_f64.to_radians(),
            max_iterations: 2,
            checkpoint_every: 25,
        }
    }
}

/// Counters of the work a smoother has done.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SmootherStats {
    /// Keyframes in the graph.
    pub keyframes: usize,
    /// Gauss–Newton iterations over the past (relinearisations).
    pub relinearisations: usize,
    /// Keyframes eliminated again by those iterations, in total.
    pub reeliminated: usize,
}

/// One fused observation of a keyframe.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Measured {
    landmark: usize,
    z: Vector2<f64>,
    /// Whitening `diag(1/σ_r, 1/σ_b)`.
    w: Matrix2<f64>,
}

/// One keyframe pose.
#[derive(Clone, Debug, PartialEq)]
struct Keyframe {
    /// Linearisation point `[x, y, φ]`.
    lin: Vector3<f64>,
    observations: Vec<Measured>,
    /// Odometry to the next keyframe and its whitening.
    odometry: Option<(Odometry, Matrix3<f64>)>,
    /// The conditional left by eliminating this pose (all but the newest keyframe).
    conditional: Option<Conditional>,
}

/// One landmark variable.
#[derive(Clone, Debug, PartialEq)]
struct Landmark {
    label: usize,
    lin: Point2<f64>,
    first_keyframe: usize,
}

/// The smoother: keyframe poses, landmarks, their factors and the eliminated chain.
#[derive(Clone, Debug)]
pub struct Smoother {
    config: SmootherConfig,
    prior_mean: Vector3<f64>,
    prior_w: Matrix3<f64>,
    keyframes: Vec<Keyframe>,
    landmarks: Vec<Landmark>,
    by_beacon: BTreeMap<usize, usize>,
    /// The dense block over the newest keyframe and the landmarks.
    block: Block,
    /// Copies of the block before the factors of keyframe `k`, for some `k`.
    checkpoints: BTreeMap<usize, Block>,
    /// The solution of the block: steps of the newest keyframe and of every landmark.
    delta: DVector<f64>,
    /// The first three columns of the block's inverse (covariance of the newest keyframe
    /// with everything).
    cov_cols: DMatrix<f64>,
    /// Odometry since the newest keyframe.
    pending: Odometry,
    since_check: usize,
    stats: SmootherStats,
}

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
    /// A smoother with the default [`SmootherConfig`], the first pose `initial_pose` and its
    /// covariance (may be zero).
    ///
    /// # Errors
    /// [`SmootherError::BadNoise`] if `initial_pose_cov` is not a covariance.
    pub fn new(initial_pose: Pose2, initial_pose_cov: Matrix3<f64>) -> Result<Self, SmootherError> {
        Self::with_config(initial_pose, initial_pose_cov, SmootherConfig::default())
    }

    /// As [`Smoother::new`] with the relinearisation settings `config`.
    ///
    /// # Errors
    /// As [`Smoother::new`].
    pub fn with_config(
        initial_pose: Pose2,
        initial_pose_cov: Matrix3<f64>,
        config: SmootherConfig,
    ) -> Result<Self, SmootherError> {
        let prior_w = factors::whitening(&initial_pose_cov).ok_or(SmootherError::BadNoise {
            keyframe: 0,
            what: "prior",
        })?;
        let mut s = Self::from_prior(initial_pose, prior_w, config);
        s.solve(0)?;
        Ok(s)
    }

    /// A smoother whose first pose is known exactly (covariance zero, floored by
    /// [`factors::COVARIANCE_FLOOR`]), as the closed loop starts: cannot fail.
    pub fn at_known_pose(initial_pose: Pose2, config: SmootherConfig) -> Self {
        let prior_w = Matrix3::identity() / factors::COVARIANCE_FLOOR.sqrt();
        let mut s = Self::from_prior(initial_pose, prior_w, config);
        s.cov_cols = DMatrix::identity(3, 3) * factors::COVARIANCE_FLOOR;
        s
    }

    /// The smoother with only the prior `‖prior_w·(x₀ − initial_pose)‖²` (not yet solved).
    fn from_prior(initial_pose: Pose2, prior_w: Matrix3<f64>, config: SmootherConfig) -> Self {
        let mean = initial_pose.to_vector();
        let mut block = Block::empty();
        let a = prior_w;
        block.add_pose(&a, &Vector3::zeros());
        let mut checkpoints = BTreeMap::new();
        checkpoints.insert(0, Block::empty());
        Self {
            config,
            prior_mean: mean,
            prior_w,
            keyframes: vec![Keyframe {
                lin: mean,
                observations: Vec::new(),
                odometry: None,
                conditional: None,
            }],
            landmarks: Vec::new(),
            by_beacon: BTreeMap::new(),
            block,
            checkpoints,
            delta: DVector::zeros(3),
            cov_cols: DMatrix::zeros(3, 3),
            pending: Odometry::default(),
            since_check: 0,
            stats: SmootherStats {
                keyframes: 1,
                ..SmootherStats::default()
            },
        }
    }

    /// The relinearisation settings.
    pub fn config(&self) -> &SmootherConfig {
        &self.config
    }

    /// Counters of the work done so far.
    pub fn stats(&self) -> SmootherStats {
        self.stats
    }

    /// Prediction: the commands `(v, ω)` held for `dt_s`, composed into the odometry since
    /// the newest keyframe, with the process noise `noise` (as the EKF's).
    pub fn predict(&mut self, v_m_per_s: f64, w_rad_per_s: f64, dt_s: f64, noise: &MotionNoise) {
        self.pending.step(v_m_per_s, w_rad_per_s, dt_s, noise);
    }

    /// The newest keyframe's estimate (linearisation point plus step).
    fn tip_estimate(&self) -> Vector3<f64> {
        let tip = self.keyframes.len() - 1;
        self.keyframes[tip].lin + self.delta.fixed_rows::<3>(0)
    }

    /// The landmark estimates `[l_1x, l_1y, …]`.
    fn landmark_estimates(&self) -> Vec<Point2<f64>> {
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

    /// Update with one scan: the observations fused at the current pose (known identity; a
    /// landmark is used once per scan, further observations of it are `rejected`). A scan
    /// with observations makes a new keyframe at the current pose; the relinearisation rule
    /// runs every [`SmootherConfig::relinearise_every`] keyframes. `mean_nis` is the mean over
    /// the scan's observations of mapped landmarks of `νᵀS⁻¹ν`, with `S` from the joint
    /// covariance before the scan.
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
        for o in obs {
            if !o.range_m.is_finite() || !o.bearing_rad.is_finite() {
                return Err(SmootherError::NonFiniteMeasurement {
                    beacon: o.beacon,
                    range_m: o.range_m,
                    bearing_rad: o.bearing_rad,
                });
            }
            if o.range_m < MIN_RANGE_M {
                return Err(SmootherError::RangeTooSmall {
                    beacon: o.beacon,
                    range_m: o.range_m,
                    min_range_m: MIN_RANGE_M,
                });
            }
        }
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

    /// [`factors::range_bearing`] with the range checked against [`MIN_RANGE_M`].
    fn checked_residual(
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
    fn add_factors(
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
    fn add_observations(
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
    fn eliminate(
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
    fn solve(&mut self, k: usize) -> Result<(), SmootherError> {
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
    fn back_substitute(&self) -> Result<Vec<Vector3<f64>>, SmootherError> {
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

    /// Relinearises every variable and re-solves, until no step exceeds the thresholds or
    /// after [`SmootherConfig::max_iterations`]·10 iterations: a batch Gauss–Newton solve of
    /// the whole problem.
    ///
    /// # Errors
    /// As [`Smoother::update`].
    pub fn relinearise_all(&mut self) -> Result<(), SmootherError> {
        self.relinearise(true)
    }

    /// The relinearisation rule (see the module documentation); with `all`, every variable
    /// is relinearised from the first keyframe.
    fn relinearise(&mut self, all: bool) -> Result<(), SmootherError> {
        let iterations = if all {
            10 * self.config.max_iterations.max(1)
        } else {
            self.config.max_iterations
        };
        for _ in 0..iterations {
            let steps = self.back_substitute()?;
            let over = |d: &Vector3<f64>| {
                d.xy().norm() > self.config.position_threshold_m
                    || d[2].abs() > self.config.heading_threshold_rad
            };
            let any_over = steps.iter().any(over)
                || (0..self.landmarks.len()).any(|j| {
                    Vector2::new(self.delta[3 + 2 * j], self.delta[4 + 2 * j]).norm()
                        > self.config.position_threshold_m
                });
            if !any_over {
                return Ok(());
            }
            let mut start = usize::MAX;
            for (k, d) in steps.iter().enumerate() {
                if all || over(d) {
                    self.keyframes[k].lin += d;
                    self.keyframes[k].lin[2] = wrap_angle(self.keyframes[k].lin[2]);
                    start = start.min(k.saturating_sub(1));
                }
            }
            for j in 0..self.landmarks.len() {
                let d = Vector2::new(self.delta[3 + 2 * j], self.delta[4 + 2 * j]);
                if all || d.norm() > self.config.position_threshold_m {
                    self.landmarks[j].lin += d;
                    start = start.min(self.landmarks[j].first_keyframe);
                }
            }
            self.reeliminate(start)?;
            self.stats.relinearisations += 1;
        }
        Ok(())
    }

    /// Eliminates the chain again from the nearest checkpoint at or before keyframe `start`,
    /// every factor linearised at the current linearisation points, and solves the block.
    fn reeliminate(&mut self, start: usize) -> Result<(), SmootherError> {
        let every = self.config.checkpoint_every.max(1);
        let (c, mut block) = self
            .checkpoints
            .range(..=start)
            .next_back()
            .map_or((0, Block::empty()), |(&c, b)| (c, b.clone()));
        let tip = self.keyframes.len() - 1;
        let zero = DVector::zeros(3 + 2 * self.landmarks.len());
        for k in c..=tip {
            if k != c && k.is_multiple_of(every) {
                self.checkpoints.insert(k, block.clone());
            }
            self.add_factors(k, &mut block, &zero)?;
            if k < tip {
                let conditional = self.eliminate(k, &mut block, &Vector3::zeros())?;
                self.keyframes[k].conditional = Some(conditional);
            }
            self.stats.reeliminated += 1;
        }
        self.block = block;
        self.solve(tip)
    }
}
