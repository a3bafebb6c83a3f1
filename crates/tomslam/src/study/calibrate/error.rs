//! The errors of a calibration.

use crate::scenario::ScenarioError;

/// An error of the calibration.
#[derive(Debug, thiserror::Error)]
pub enum CalibrateError {
    /// A knob name that does not exist.
    #[error(
        "unknown knob `{0}`; use v_var_per_speed, w_var_per_speed, speed_noise_scale, floor_noise_scale, sensor_noise_scale, max_range, fin_depth_scale or fuse_min_travel"
    )]
    UnknownKnob(String),
    /// An option out of range.
    #[error("calibration option `{field}` = {value}: {reason}")]
    Option {
        /// The option.
        field: &'static str,
        /// Its value.
        value: String,
        /// What would be valid.
        reason: String,
    },
    /// The base scenario or a candidate is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// The scenario has no drive action named like one of the paper's.
    #[error(
        "the scenario has no forward or backward action named like the paper's (fwd5 … back15), so there is nothing to compare"
    )]
    NoPaperActions,
    /// Data collection failed for a candidate.
    #[error("data collection failed for {knobs}: {message}")]
    Collect {
        /// The candidate's knob values.
        knobs: String,
        /// The failure.
        message: String,
    },
    /// The optimiser failed.
    #[error("the Nelder–Mead search failed: {0}")]
    Solver(String),
    /// No candidate gave data that could be fitted.
    #[error("no candidate gave data the fit accepts; the last failure: {0}")]
    NoFeasibleCandidate(String),
}
