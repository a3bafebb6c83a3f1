//! EKF-SLAM, Section II-A, eqs. (1)–(7).
//!
//! The state is `x = [x_r, y_r, φ, l_1x, l_1y, …, l_mx, l_my]ᵀ` (m, m, rad, m, …) with
//! covariance `P` (eq. 4), stored as dynamic `DVector`/`DMatrix` because it grows as
//! landmarks are mapped; the small blocks use fixed-size matrices.
//!
//! * [`EkfSlam::predict`](crate::ekf::EkfSlam::predict) — eq. (5), robot rows and columns only;
//!   [`EkfSlam::predict_steps`](crate::ekf::EkfSlam::predict_steps) runs several in a row with
//!   one pass over the robot–map block.
//! * [`EkfSlam::update`](crate::ekf::EkfSlam::update) — eqs. (6)–(7), one observation at a time, Joseph form; new
//!   landmarks are initialised with full cross-covariances.
//!
//! The motion and observation models and their Jacobians are [`crate::world`]'s, shared with
//! the simulator.
//!
//! # Two variants: where the Jacobians are evaluated
//!
//! Both variants propagate and update the *same* state and covariance with the *same*
//! nonlinear models (`x̂ ← f(x̂, u)`, `ν = z − h(x̂)` at the latest estimate); they differ only in
//! the points at which the Jacobians `Φ` (of `f`) and `H` (of `h`) are evaluated. A scenario
//! picks one in its `[filter]` table ([`Jacobians`]); [`EkfSlam::with_jacobians`] builds either.
//!
//! * [`Jacobians::Standard`] — the textbook EKF: `Φ_k` at the updated pose `x̂_{r,k|k}`, i.e.
//!   `Φ_k = [[I, J·v·dt·(cos φ̂_{k|k}, sin φ̂_{k|k})ᵀ], [0, 1]]` with `J = [[0, −1], [1, 0]]`,
//!   and `H` at the current robot and landmark estimates.
//!
//!   Known limitation: planar SLAM has three unobservable directions (a global translation
//!   and a global rotation of robot and map together). Linearised at ever-changing estimates,
//!   the standard EKF's linear model has only two: it "observes" the global heading and gains
//!   information it does not have, so it can become over-confident once the heading
//!   uncertainty is large or the run is long (Bailey et al. 2006; Huang & Dissanayake 2007;
//!   Huang, Mourikis & Roumeliotis 2008).
//!
//! * [`Jacobians::FirstEstimates`] — the first-estimates Jacobian EKF (FEJ-EKF; Huang,
//!   Mourikis & Roumeliotis, *Analysis and improvement of the consistency of extended Kalman
//!   filter based SLAM*, ICRA 2008; *Observability-based rules for designing consistent EKF
//!   SLAM estimators*, IJRR 2010):
//!
//!   - motion: `Φ_k = [[I, J·(p̂_{k+1|k} − p̂_{k|k−1})], [0, 1]]`
//!     ([`first_estimates_motion_jacobian`]) — the displacement between two *propagated*
//!     positions instead of `p̂_{k+1|k} − p̂_{k|k}`;
//!   - observation of landmark `i`: `H` at the robot's propagated pose `x̂_{r,k|k−1}` (the
//!     same for every observation of a scan, although the sequential update moves the
//!     estimate between them) and the landmark's *first* estimate `l̂_i` (the value it was
//!     initialised with);
//!   - the process-noise Jacobian `F_u` and the initialisation Jacobians `G_v`, `G_z` stay at
//!     the latest estimate (they do not enter the observability matrix).
//!
//!   With these points `Φ(k, 0) = Φ_{k−1}⋯Φ_0 = [[I, J·(p̂_{k|k−1} − p̂_{0|−1})], [0, 1]]`
//!   telescopes, and `H_k·Φ(k, 0)` annihilates the three directions
//!   `N = [[I₂, J·p̂_0], [0, 1], [I₂, J·l̂_i]…]` at every `k`: the linearised filter has the
//!   nonlinear system's unobservable subspace and gains no spurious heading information.
//!   `tests/it/ekf_first_estimates.rs` checks the telescoping product, the null space (and
//!   that the standard Jacobians break it), and both variants against a dense textbook EKF.
//!
//!   Why this variant rather than the right-invariant EKF (Barrau & Bonnabel 2015), which
//!   has the same observability property: the FEJ-EKF keeps the state, the additive error
//!   and therefore `P` in the coordinates the rest of the crate reads — the error bound
//!   `p = max diag P_rr` ([`crate::metric`]), the planner and the controllers see the same
//!   covariance without a change of coordinates — and the update keeps its sparse Joseph
//!   form at the same cost (one extra pose and one point per landmark of bookkeeping). The
//!   invariant EKF carries the covariance of a Lie-group error, which every reader of `P_rr`
//!   would have to map back at the estimate.
//!
//! * [`Jacobians::Ideal`] — the ideal EKF, a simulation-only diagnostic: the motion
//!   Jacobians at the true pose before each step, the observation Jacobians (and those of a
//!   landmark's initialisation) at the true pose and the true beacon position, which the
//!   simulation hands in ([`EkfSlam::set_true_pose`], [`EkfSlam::set_true_beacons`]). It is
//!   what the standard EKF would be if its linearisation points were exact, the usual
//!   reference of consistency; without the truth it falls back to the estimate.
//!
//! # What the variants do in this project
//!
//! Measured with `tests/it/ekf_consistency_loop.rs` (50 seeded closed-loop runs, share of
//! scans at which the mean pose NEES lies in its 95 % band): on the default mission the
//! standard EKF is consistent (98 %) and the FEJ-EKF is under-confident in heading (pose
//! 90 %, heading 73 %); its larger `P` keeps the paper's heuristic, tuned on the standard
//! filter, turning back short of the destination on most seeds. With several turn-backs both
//! are consistent (98 %, 97 %). On a long slow exploration, over 200 runs, the FEJ-EKF is
//! consistent (pose 97.4 %, position 98.5 %, heading 99.2 %) and the standard EKF is
//! over-confident in position (89.9 %; pose 93.5 %). (Over only 50 runs the share depends
//! on the seeds: seeds 1–50 give 68 % and 72 %, other blocks of 50 give 93–99.6 % for both.)
//! Where heading uncertainty grows large the FEJ-EKF does what it is
//! for: in an open corridor (beacons seen from up to 20 m) with 2° bearing noise and larger
//! heading-rate noise the standard EKF is over-confident in heading (86 % of scans in band)
//! and the FEJ-EKF is consistent (pose 92 %, heading 95 %). The standard EKF stays the
//! default, so existing results do not change.
//! The FEJ-EKF's own known weakness — Jacobians at a first estimate that was poor stay
//! poor — is mild here but not absent: beacons are observed from 1–5 m, where a first
//! estimate a few centimetres off turns the observation Jacobian by a few degrees.
//!
//! Both variants cost the same per scan (`benches/ekf.rs`, group `ekf_scan_period`).

mod augment;
mod from_estimate;
pub mod gate;
mod ideal;
mod information;
mod predict;
mod update;
pub(crate) use update::CovarianceForm;

pub use from_estimate::EstimateError;
pub(crate) use information::Information;
pub use predict::first_estimates_motion_jacobian;
pub(crate) use update::{InvalidObservation, check_observations};

use crate::geometry::Pose2;
pub use crate::scenario::Jacobians;
use nalgebra::{DMatrix, DVector, Matrix2, Matrix3, Point2, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::Arc;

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
///
/// Cloning keeps the variant ([`EkfSlam::jacobians`]) and the first estimates, so a planner
/// that predicts on a clone predicts with the filter's own equations.
#[derive(Clone, Debug)]
pub struct EkfSlam {
    x: DVector<f64>,
    p: DMatrix<f64>,
    labels: Vec<Option<usize>>,
    by_beacon: BTreeMap<usize, usize>,
    /// Where the Jacobians are evaluated.
    jacobians: Jacobians,
    /// The robot pose after the latest prediction, before any update (`x̂_{r,k|k−1}`; the
    /// initial pose before the first prediction): the first-estimates linearisation point.
    propagated_pose: Pose2,
    /// Each landmark's estimate when it was initialised, in state order.
    first_estimates: Vec<Point2<f64>>,
    /// Reused work space of the update (six columns of length `n`).
    scratch: Vec<f64>,
    /// The truth the ideal EKF linearises at ([`Jacobians::Ideal`]; unused by the others).
    truth: Truth,
}

/// What the simulation knows and the filter does not.
#[derive(Clone, Debug, Default)]
struct Truth {
    /// The true pose: before the motion step about to be predicted, or at the scan about to
    /// be fused.
    pose: Option<Pose2>,
    /// The true beacon positions, by beacon index (the landmark labels).
    beacons: Option<Arc<[Point2<f64>]>>,
}

impl EkfSlam {
    /// A standard filter ([`Jacobians::Standard`]) with no landmarks, the pose estimate
    /// `initial_pose` and its covariance (symmetrised; may be zero, as in the paper's
    /// `p_0 = 0`).
    pub fn new(initial_pose: Pose2, initial_pose_cov: Matrix3<f64>) -> Self {
        Self::with_jacobians(initial_pose, initial_pose_cov, Jacobians::Standard)
    }

    /// As [`EkfSlam::new`], with the Jacobians evaluated as `jacobians` says.
    pub fn with_jacobians(
        initial_pose: Pose2,
        initial_pose_cov: Matrix3<f64>,
        jacobians: Jacobians,
    ) -> Self {
        let mut p = DMatrix::zeros(3, 3);
        p.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(0.5 * (initial_pose_cov + initial_pose_cov.transpose())));
        Self {
            x: DVector::from_column_slice(initial_pose.to_vector().as_slice()),
            p,
            labels: Vec::new(),
            by_beacon: BTreeMap::new(),
            jacobians,
            propagated_pose: initial_pose,
            first_estimates: Vec::new(),
            scratch: Vec::new(),
            truth: Truth::default(),
        }
    }

    /// Where this filter evaluates its Jacobians.
    pub fn jacobians(&self) -> Jacobians {
        self.jacobians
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
