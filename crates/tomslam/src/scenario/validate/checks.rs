//! The checks every table's validation uses: the error naming a field, its value and what
//! would be valid, and the checks of a number, a point and a list's length.

use crate::scenario::ScenarioError;
use nalgebra::Point2;

pub(super) fn invalid(
    field: impl Into<String>,
    value: impl ToString,
    reason: impl Into<String>,
) -> ScenarioError {
    let mut value = value.to_string();
    // `f64`'s `Display` writes 1e300 with 301 digits: say it in scientific notation instead.
    if value.len() > 24
        && let Ok(x) = value.parse::<f64>()
    {
        value = format!("{x:e}");
    }
    ScenarioError::Invalid {
        field: field.into(),
        value,
        reason: reason.into(),
    }
}

/// Checks that `x` is finite and strictly positive.
pub(crate) fn positive(field: &str, x: f64) -> Result<f64, ScenarioError> {
    if !x.is_finite() {
        return Err(invalid(field, x, "must be a finite number"));
    }
    if x <= 0.0 {
        return Err(invalid(field, x, "must be greater than zero"));
    }
    Ok(x)
}

/// Checks that `x` is finite and not negative.
pub(crate) fn non_negative(field: &str, x: f64) -> Result<f64, ScenarioError> {
    if !x.is_finite() {
        return Err(invalid(field, x, "must be a finite number"));
    }
    if x < 0.0 {
        return Err(invalid(field, x, "must not be negative"));
    }
    Ok(x)
}

pub(super) fn finite_point(field: &str, p: [f64; 2]) -> Result<Point2<f64>, ScenarioError> {
    if !(p[0].is_finite() && p[1].is_finite()) {
        return Err(invalid(
            field,
            format!("{p:?}"),
            "coordinates must be finite numbers",
        ));
    }
    Ok(Point2::new(p[0], p[1]))
}

/// Checks that `x ≤ max`, for values that are finite but absurd (a speed of 1e300 m/s).
pub(crate) fn at_most(field: &str, x: f64, max: f64, what: &str) -> Result<f64, ScenarioError> {
    if x > max {
        let reason = if what.is_empty() {
            format!("must be at most {max}")
        } else {
            format!("must be at most {max} ({what})")
        };
        return Err(invalid(field, x, reason));
    }
    Ok(x)
}

/// Checks that a list has at most `max` entries.
pub(super) fn count(field: &str, n: usize, max: usize, what: &str) -> Result<(), ScenarioError> {
    if n > max {
        return Err(invalid(
            field,
            format!("{n} entries"),
            format!("give at most {max} {what}"),
        ));
    }
    Ok(())
}
