//! The errors of the regression.

use super::MAX_P;
use thiserror::Error;

/// Errors of the regression.
#[derive(Debug, Error)]
pub enum FitError {
    /// Too few rows for the two parameters plus an error estimate.
    #[error("action `{action}`: {rows} usable rows; at least 3 are needed to fit α and β")]
    TooFewRows {
        /// Action.
        action: String,
        /// Usable rows.
        rows: usize,
    },
    /// All `p_k` are equal, so `β` is not identifiable.
    #[error("action `{action}`: all p_k equal {p}; vary p_k to identify β")]
    ConstantP {
        /// Action.
        action: String,
        /// The common value.
        p: f64,
    },
    /// A non-finite or negative value.
    #[error(
        "row {row} (action `{action}`): {field} = {value} is not a finite number in [0, {MAX_P}] (an error bound is a variance)"
    )]
    BadRow {
        /// 1-based data row.
        row: usize,
        /// Action.
        action: String,
        /// Column.
        field: &'static str,
        /// Value.
        value: f64,
    },
    /// A data row names an action that is not in the model.
    #[error("row {row}: unknown action `{action}`")]
    UnknownAction {
        /// 1-based data row.
        row: usize,
        /// Action.
        action: String,
    },
    /// Increments of mixed sign that are all zero on one side, or zero everywhere.
    #[error("action `{action}`: increments p_(k+1) − p_k are all zero; no power law to fit")]
    ZeroIncrements {
        /// Action.
        action: String,
    },
    /// The regression did not converge.
    #[error("action `{action}`: Levenberg–Marquardt stopped without converging ({status})")]
    NoConvergence {
        /// Action.
        action: String,
        /// The optimiser's status.
        status: String,
    },
    /// No data rows at all.
    #[error("no transitions to fit: the file has a header but no data rows")]
    NoRows,
    /// The floor below which rows are not fitted is not positive.
    #[error("p floor {0}: must be a finite number > 0 (a power law p^β is not defined at 0)")]
    BadFloor(f64),
    /// Bad quantile.
    #[error("w0 quantile {0} must lie in [0, 1]")]
    BadQuantile(f64),
    /// A log file could not be read as transitions.
    #[error("{}: {reason}", if *row == 0 { "header".to_owned() } else { format!("data row {row} (line {})", row + 1) })]
    BadCsv {
        /// 1-based data row (0: the header).
        row: usize,
        /// What is wrong.
        reason: String,
    },
}
