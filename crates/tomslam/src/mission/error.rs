//! Why a run aborts: the mission's error, the limit on the filter's map, and a back end's
//! error as a mission error.

use super::BackendError;
use crate::action::Heading;
use crate::ekf::EkfError;

/// An error that aborts a run.
#[derive(Debug, thiserror::Error)]
pub enum MissionError {
    /// The controller chose an action the heading does not allow.
    #[error(
        "step {step}: controller chose `{action}`, which is not allowed while facing {heading}"
    )]
    InadmissibleAction {
        /// Decision step.
        step: usize,
        /// Action name.
        action: String,
        /// Heading at the time.
        heading: Heading,
    },
    /// The controller chose an index outside the action set.
    #[error("step {step}: controller chose action index {index}, but there are {count} actions")]
    NoSuchAction {
        /// Decision step.
        step: usize,
        /// Index given.
        index: usize,
        /// Size of the action set.
        count: usize,
    },
    /// The filter's covariance stopped being a covariance (non-finite or negative variance).
    #[error(
        "EKF diverged at t = {time_s:.1} s: {what}; likely cause: process or sensor noise, or a speed, far outside what the filter can represent (check robot.sigma_*, sensor.sigma_* and the actions' speeds)"
    )]
    FilterDiverged {
        /// Simulated time (s).
        time_s: f64,
        /// What was found.
        what: String,
    },
    /// The filter failed.
    #[error("EKF failed at t = {time_s:.1} s: {source}")]
    Filter {
        /// Simulated time (s).
        time_s: f64,
        /// The filter's error.
        source: EkfError,
    },
    /// The smoother failed.
    #[error("smoother failed at t = {time_s:.1} s: {source}")]
    Smoother {
        /// Simulated time (s).
        time_s: f64,
        /// The smoother's error.
        source: crate::smoother::SmootherError,
    },
    /// A leg's piece of the path could not be made (a leg of no length).
    #[error("leg {leg}: {source}")]
    Leg {
        /// Index of the leg.
        leg: usize,
        /// Why the piece is no path.
        source: crate::geometry::PolylineError,
    },
    /// The filter's map grew past [`MAX_LANDMARKS`].
    #[error(
        "at t = {time_s:.1} s the filter's map holds {count} landmarks, more than the limit of {limit} (tomslam::mission::MAX_LANDMARKS); with nearest-neighbour association a tight sensor.gate_chi2 starts new landmarks for beacons already mapped"
    )]
    TooManyLandmarks {
        /// Simulated time (s).
        time_s: f64,
        /// Landmarks in the state.
        count: usize,
        /// The limit.
        limit: usize,
    },
}

/// Largest number of landmarks in the filter's state: twice the most beacons a scenario may
/// have ([`crate::scenario::MAX_BEACONS`]); only nearest-neighbour association can map a
/// beacon more than once.
pub const MAX_LANDMARKS: usize = 2 * crate::scenario::MAX_BEACONS;

/// The mission's error for a back end's error at `time_s`.
pub(super) fn backend_error(time_s: f64, e: BackendError) -> MissionError {
    match e {
        BackendError::Ekf(source) => MissionError::Filter { time_s, source },
        BackendError::Smoother(source) => MissionError::Smoother { time_s, source },
    }
}
