//! Validation of `[collect]`: the counts and factors of the collection protocol.

use super::checks::invalid;
use crate::scenario::ScenarioError;
use crate::scenario::config::ScenarioConfig;
use crate::scenario::fields::{check_number as check, count_bounds};

/// `[collect]`: counts and factors in range.
pub(super) fn collect(config: &ScenarioConfig) -> Result<(), ScenarioError> {
    let c = &config.collect;
    for (field, n) in [
        ("collect.seeds_per_pair", c.seeds_per_pair),
        ("collect.steps_per_run", c.steps_per_run),
    ] {
        let (min, max) = count_bounds(field)?;
        if n < min || n > max {
            return Err(invalid(
                field,
                n,
                format!("must be between {min} and {max}"),
            ));
        }
    }
    for (i, f) in c.boost_fractions.iter().enumerate() {
        if !(f.is_finite() && (0.0..1.0).contains(f)) {
            return Err(invalid(
                format!("collect.boost_fractions[{i}]"),
                f,
                "must be in [0, 1)",
            ));
        }
    }
    let upper = check("collect.upper_factor", c.upper_factor)?;
    let lower = check("collect.lower_factor", c.lower_factor)?;
    if lower >= upper {
        return Err(invalid(
            "collect.lower_factor",
            lower,
            format!("must be below collect.upper_factor = {upper}"),
        ));
    }
    Ok(())
}
