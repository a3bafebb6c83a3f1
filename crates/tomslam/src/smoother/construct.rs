//! Making a smoother from its first pose, and its settings and counters.

use super::elimination::Block;
use super::factors::{self, Odometry};
use super::{Keyframe, Smoother, SmootherConfig, SmootherError, SmootherStats};
use crate::geometry::Pose2;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use std::collections::BTreeMap;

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
}
