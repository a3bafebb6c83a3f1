//! EKF-SLAM, Section II-A, eqs. (1)–(7).
//!
//! The state is `x = [x_r, y_r, φ, l_1x, l_1y, …, l_mx, l_my]ᵀ` (m, m, rad, m, …) with
//! covariance `P` (eq. 4), stored as dynamic `DVector`/`DMatrix` because it grows as
//! landmarks are mapped; the small blocks use fixed-size matrices.
//!
//! * [`EkfSlam::predict`](crate::ekf::EkfSlam::predict) — eq. (5), robot rows and columns only.
//! * [`EkfSlam::update`](crate::ekf::EkfSlam::update) — eqs. (6)–(7), one observation at a time, Joseph form; new
//!   landmarks are initialised with full cross-covariances.
//!
//! The motion and observation models and their Jacobians are [`crate::world`]'s, shared with
//! the simulator.
//!
//! Known limitation: like every standard EKF-SLAM, the filter linearises at the current
//! estimate, which makes it over-confident once the heading uncertainty is large
//! (Bailey et al. 2006; Huang & Dissanayake 2007). `tests/ekf_consistency.rs` keeps a
//! characterisation test of this.

mod augment;
mod predict;
mod update;

use crate::geometry::Pose2;
use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Point2, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Smallest range (m) the filter accepts, measured or predicted: the observation Jacobian
/// has `1/r` and `1/r²` terms, so a shorter range would give huge or NaN entries.
pub const MIN_RANGE_M: f64 = 0.01;

/// With [`crate::world::Association::NearestNeighbour`], an observation starts a new landmark only when its
/// smallest Mahalanobis distance exceeds this multiple of the gate (`4 × 9.21 ≈ 36.8`, a χ²₂
/// tail probability of about 1e-8).
pub const NEW_LANDMARK_GATE_FACTOR: f64 = 4.0;

/// Errors of the filter update.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EkfError {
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
    /// The range predicted from the estimate is below [`MIN_RANGE_M`] (the robot estimate sits
    /// on the landmark estimate).
    #[error(
        "beacon {beacon}: predicted range {range_m} m to landmark {landmark} is below the minimum {min_range_m} m"
    )]
    PredictedRangeTooSmall {
        /// Beacon index of the observation.
        beacon: usize,
        /// Index of the landmark in the map.
        landmark: usize,
        /// The predicted range (m).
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
    /// The innovation covariance `S` failed its Cholesky factorisation.
    #[error(
        "beacon {beacon}: innovation covariance for landmark {landmark} is not positive definite"
    )]
    InnovationNotPositiveDefinite {
        /// Beacon index of the observation.
        beacon: usize,
        /// Index of the landmark in the map.
        landmark: usize,
    },
}

/// What one [`EkfSlam::update`] did.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScanReport {
    /// Observations in the scan.
    pub observed: usize,
    /// Observations that initialised a new landmark.
    pub initialised: usize,
    /// Observations skipped: their landmark was already updated in this scan, or (nearest
    /// neighbour) they fell between the gate and the new-landmark threshold.
    pub rejected: usize,
    /// Mean normalised innovation squared `νᵀS⁻¹ν` over the updates of already-mapped
    /// landmarks in this scan; `None` if there were none.
    pub mean_nis: Option<f64>,
}

/// One mapped landmark.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LandmarkEstimate {
    /// Beacon index: with [`crate::world::Association::KnownIdentity`] the identity; with
    /// [`crate::world::Association::NearestNeighbour`] the beacon index of the observation that initialised
    /// it (a label for evaluation, never used for matching).
    pub beacon: Option<usize>,
    /// Estimated position (m).
    pub position: Point2<f64>,
    /// Position covariance (m²).
    pub covariance: Matrix2<f64>,
}

/// The EKF-SLAM filter: the joint estimate of the robot pose and the landmark map.
#[derive(Clone, Debug)]
pub struct EkfSlam {
    x: DVector<f64>,
    p: DMatrix<f64>,
    labels: Vec<Option<usize>>,
    by_beacon: BTreeMap<usize, usize>,
    /// Reused work space of the update (six columns of length `n`).
    scratch: Vec<f64>,
}

impl EkfSlam {
    /// A filter with no landmarks, the pose estimate `initial_pose` and its covariance
    /// (symmetrised; may be zero, as in the paper's `p_0 = 0`).
    pub fn new(initial_pose: Pose2, initial_pose_cov: Matrix3<f64>) -> Self {
        let mut p = DMatrix::zeros(3, 3);
        p.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(0.5 * (initial_pose_cov + initial_pose_cov.transpose())));
        Self {
            x: DVector::from_column_slice(initial_pose.to_vector().as_slice()),
            p,
            labels: Vec::new(),
            by_beacon: BTreeMap::new(),
            scratch: Vec::new(),
        }
    }

    /// The pose estimate.
    pub fn pose(&self) -> Pose2 {
        Pose2::from_vector(&Vector3::new(self.x[0], self.x[1], self.x[2]))
    }

    /// Overwrites the robot pose mean, leaving the covariance and the map untouched. Used by
    /// the planner ([`crate::plan`]) to put its nominal mean on the path at each decision
    /// node, so that the mean (and with it every Jacobian) depends on the node only.
    pub fn set_pose(&mut self, pose: Pose2) {
        self.x.fixed_rows_mut::<3>(0).copy_from(&pose.to_vector());
    }

    /// The beacon label of each mapped landmark, in state order (see
    /// [`LandmarkEstimate::beacon`]), without copying the landmark blocks.
    pub fn landmark_labels(&self) -> &[Option<usize>] {
        &self.labels
    }

    /// The pose covariance `P_rr` (m², m·rad, rad²).
    pub fn pose_covariance(&self) -> Matrix3<f64> {
        self.p.fixed_view::<3, 3>(0, 0).into_owned()
    }

    /// The full state `[x, y, φ, l_1x, l_1y, …]ᵀ`.
    pub fn state(&self) -> &DVector<f64> {
        &self.x
    }

    /// The full covariance `P` (eq. 4).
    pub fn covariance(&self) -> &DMatrix<f64> {
        &self.p
    }

    /// Number of mapped landmarks.
    pub fn landmark_count(&self) -> usize {
        self.labels.len()
    }

    /// The mapped landmarks, in the order they were initialised (state order).
    pub fn landmarks(&self) -> Vec<LandmarkEstimate> {
        self.labels
            .iter()
            .enumerate()
            .map(|(j, &beacon)| {
                let l = 3 + 2 * j;
                LandmarkEstimate {
                    beacon,
                    position: Point2::new(self.x[l], self.x[l + 1]),
                    covariance: self.p.fixed_view::<2, 2>(l, l).into_owned(),
                }
            })
            .collect()
    }
}
