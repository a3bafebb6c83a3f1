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

mod config;
mod construct;
mod error;
mod estimate;
mod linearise;
mod relinearise;
mod update;

pub use config::{SmootherConfig, SmootherStats};
pub use error::SmootherError;

use elimination::{Block, Conditional};
use factors::Odometry;
use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Point2, Vector2, Vector3};
use std::collections::BTreeMap;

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
