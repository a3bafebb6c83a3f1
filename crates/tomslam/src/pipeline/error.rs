//! What can stop a reproduction ([`ReproduceError`]).

use crate::collect::CollectError;
use crate::mission::MissionError;
use crate::model::fit::FitError;

/// What can stop a reproduction.
#[derive(Debug, thiserror::Error)]
pub enum ReproduceError {
    /// Data collection failed.
    #[error("data collection: {0}")]
    Collect(#[from] CollectError),
    /// Fitting failed.
    #[error("model fitting: {0}")]
    Fit(#[from] FitError),
    /// A closed-loop run failed.
    #[error("closed loop: {0}")]
    Mission(#[from] MissionError),
    /// Neither DP law has a value from the start, so there is nothing to reproduce.
    #[error("neither DP law has a value from the start: {fitted}; {published}")]
    NoDpLaw {
        /// Why the fitted model's DP has none.
        fitted: String,
        /// Why the published model's DP has none.
        published: String,
    },
}
