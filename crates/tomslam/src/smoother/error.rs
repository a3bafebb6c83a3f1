//! The smoother's errors.

use crate::ekf::EstimateError;

/// Errors of the smoother.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SmootherError {
    /// A measured range is below [`MIN_RANGE_M`].
    ///
    /// [`MIN_RANGE_M`]: crate::ekf::MIN_RANGE_M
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
    ///
    /// [`MIN_RANGE_M`]: crate::ekf::MIN_RANGE_M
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

impl From<crate::ekf::InvalidObservation> for SmootherError {
    fn from(e: crate::ekf::InvalidObservation) -> Self {
        use crate::ekf::{InvalidObservation, MIN_RANGE_M};
        match e {
            InvalidObservation::NonFinite {
                beacon,
                range_m,
                bearing_rad,
            } => SmootherError::NonFiniteMeasurement {
                beacon,
                range_m,
                bearing_rad,
            },
            InvalidObservation::RangeTooSmall { beacon, range_m } => SmootherError::RangeTooSmall {
                beacon,
                range_m,
                min_range_m: MIN_RANGE_M,
            },
        }
    }
}
